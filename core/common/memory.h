#pragma once
/// Resident memory of this process, for the benchmark's per-algorithm peak memory. Linux only
/// (reads /proc/self/status); elsewhere the functions return 0 / false.
#include <cstddef>

namespace rasor {

/// Current resident set size (bytes).
std::size_t currentRssBytes();
/// Peak resident set size since start or since the last successful resetPeakRss() (bytes).
std::size_t peakRssBytes();
/// Resets the kernel's peak-RSS mark to the current RSS (writes 5 to /proc/self/clear_refs);
/// false when the kernel does not allow it, so the peak then covers the whole process life.
bool resetPeakRss();

/// Lets the main heap serve whole-scan buffers (10 MB points, LZF blocks) from 2 MB transparent
/// huge pages, kept between scans: blocks up to 256 MB come from the heap instead of fresh
/// mappings, freed heap stays mapped, and the heap's first `reserve_bytes` are marked
/// MADV_HUGEPAGE. A fresh mapping costs one page fault per 4 kB on first touch, which on virtual
/// machines was a fifth of a `segment` run. For short-lived programs (rasor-cli); returns false
/// where the kernel or libc does not offer it (nothing changes then).
bool preferHugePagesForLargeBuffers(std::size_t reserve_bytes = std::size_t(96) << 20);

}  // namespace rasor
