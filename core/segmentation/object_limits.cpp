#include "core/segmentation/object_limits.h"

#include "core/geometry/moments.h"

namespace rasor {

bool exceedsObjectLimits(const Cloud& cloud, const std::vector<int>& idx, const ObjectLimits& limits) {
  return static_cast<int>(idx.size()) > limits.max_size || majorLength(cloud, idx) > limits.max_length;
}

int applyObjectLimits(const Cloud& cloud, const ObjectLimits& limits, VoxelSegments& segments) {
  int changed = 0;
  for (auto& s : segments)
    if (s.kind == SegmentKind::Object && exceedsObjectLimits(cloud, s.voxels, limits)) {
      s.kind = SegmentKind::Background;
      ++changed;
    }
  return changed;
}

}  // namespace rasor
