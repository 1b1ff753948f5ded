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

}  // namespace rasor
