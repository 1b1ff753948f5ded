#include "core/common/memory.h"

#include <malloc.h>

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

}  // namespace rasor
