#include "core/common/memory.h"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>

#include <fstream>
#include <string>

namespace rasor {

namespace {

/// A "VmXXX:   1234 kB" line of /proc/self/status in bytes, 0 when absent.
std::size_t statusField(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(in, line))
    if (line.compare(0, prefix.size(), prefix) == 0) return std::stoull(line.substr(prefix.size())) * 1024;
  return 0;
}

}  // namespace

std::size_t currentRssBytes() { return statusField("VmRSS"); }

std::size_t peakRssBytes() { return statusField("VmHWM"); }

bool resetPeakRss() {
  // Memory that earlier work freed but the allocator kept would be reused without showing up in
  // the peak; hand it back first.
  malloc_trim(0);
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

bool preferHugePagesForLargeBuffers(std::size_t reserve_bytes) {
#if defined(__linux__) && defined(M_MMAP_THRESHOLD) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  if (mallopt(M_MMAP_THRESHOLD, 256 << 20) == 0) return false;
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // Grow the heap once, mark the grown part, and hand it back to malloc, which keeps it (trim
  // threshold) and serves the large blocks from it.
  void* block = std::malloc(reserve_bytes);
  if (!block) return false;
  const auto at = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t begin = (at + kHuge - 1) & ~(kHuge - 1), end = (at + reserve_bytes) & ~(kHuge - 1);
  const bool marked = end > begin && madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE) == 0;
  std::free(block);
  return marked;
#else
  (void)reserve_bytes;
  return false;
#endif
}

}  // namespace rasor
