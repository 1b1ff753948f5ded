#pragma once
/// The size limits of an object candidate, shared by every algorithm: what a robot picks up from
/// a table, a shelf or a drawer is never huge, while walls, floors, furniture fronts, shelf boards
/// and table edges that an algorithm did not take for support are. Candidates beyond either limit
/// are background. The two parameters are declared once here and bound into each algorithm's set,
/// so their keys, ranges, defaults and help are the same everywhere.
#include <vector>

#include "core/common/point_types.h"
#include "core/params/binding.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

struct ObjectLimits {
  int max_size = 0;        ///< voxels
  float max_length = 0.f;  ///< extent along the main axis (m, majorLength)
};

/// Declares `max_object_size` and `max_object_length` for the ObjectLimits member `limits`.
template <typename Config>
ParameterBinding<Config>& bindObjectLimits(ParameterBinding<Config>& b, ObjectLimits Config::*limits) {
  return b
      .number([limits](Config& c) -> int& { return (c.*limits).max_size; }, "max_object_size", "Maximum object size",
              "voxels", 10, 10000000, 100, 20000,
              "Larger object candidates are background (walls, floors, furniture), not objects.")
      .number([limits](Config& c) -> float& { return (c.*limits).max_length; }, "max_object_length",
              "Maximum object length", "m", 0.05, 10, 0.05, 0.6,
              "Object candidates longer than this along their main axis are background: table edges, shelf "
              "boards, walls.");
}

/// True when the voxel set `idx` of `cloud` is larger or longer than `limits` allow.
bool exceedsObjectLimits(const Cloud& cloud, const std::vector<int>& idx, const ObjectLimits& limits);

/// Turns every Object segment that exceeds `limits` into Background; returns how many.
int applyObjectLimits(const Cloud& cloud, const ObjectLimits& limits, VoxelSegments& segments);

}  // namespace rasor
