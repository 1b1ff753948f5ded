#pragma once
/// Limits and checks of scan files, shared by loadScan and batch readers (sweeps).
#include <cstddef>
#include <string>

#include "core/io/pcd_codec.h"

namespace rasor {

/// Default ceiling on the points of one scan: 50 million, 160 times a Kinect v1 frame and well
/// above any RGB-D or lidar frame (about 1.6 GB as XYZRGBA). A header claiming more is refused
/// before anything is allocated.
constexpr std::size_t kDefaultMaxScanPoints = 50'000'000;

/// The ceiling in force: the environment variable RASOR_MAX_POINTS when set to a positive
/// integer, else kDefaultMaxScanPoints (read once).
std::size_t maxScanPoints();

/// Runs loadScan's checks of `path` without parsing the points: regular file (a FIFO or device
/// is an IoError), overflow-checked header arithmetic, sizes bounded by the file and
/// maxScanPoints(), x/y/z float32, rgb/rgba 4 bytes, label one non-negative integer, every ASCII
/// value a number of its field's type. Cheap for binary files, so a batch (a sweep) can refuse a
/// bad scan before it creates anything. Throws what loadScan would (IoError / FormatError).
void checkScanFile(const std::string& path);

/// checkScanFile for a PCD file, returning the header it validated (for readers of fields
/// loadScan does not keep, such as a prediction's segment ids).
PcdHeader checkPcdHeader(const std::string& path);

}  // namespace rasor
