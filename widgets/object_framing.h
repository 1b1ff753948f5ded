#pragma once
/// Where the objects of a segmentation are, for the camera: the 3-D view pivots on them and
/// View > Frame Objects looks at them, instead of the middle of the whole cloud (which in a room
/// scan is the back wall).
#include <QVector3D>

#include <cstdint>
#include <optional>
#include <vector>

#include "core/io/scan.h"

namespace rasor {

/// Axis-aligned bounds and centroid of the object points of a result (sensor frame, m).
struct ObjectBounds {
  QVector3D lo, hi;
  QVector3D centroid;
  int points = 0;
};

/// The finite points of `cloud` whose `labels` entry is non-zero (an object candidate);
/// nullopt when there is none or the sizes differ.
std::optional<ObjectBounds> objectBounds(const Cloud& cloud, const std::vector<std::uint32_t>& labels);

}  // namespace rasor
