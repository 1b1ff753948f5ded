#include "core/segmentation/furniture_panels.h"

#include <cmath>
#include <string>

#include "core/geometry/moments.h"
#include "core/geometry/plane.h"

namespace rasor {

namespace {

/// Least-squares planes of the Support segments of `segments` (those with at least 3 voxels).
std::vector<Eigen::Vector4f> supportPlanes(const Cloud& cloud, const VoxelSegments& segments) {
  std::vector<Eigen::Vector4f> planes;
  for (const auto& s : segments)
    if (s.kind == SegmentKind::Support && s.voxels.size() >= 3) planes.push_back(fitPlaneLeastSquares(cloud, s.voxels));
  return planes;
}

/// Turns every Object segment that is a panel on one of the Support segments' planes into
/// Background; returns how many.
int panelsToBackground(const Cloud& cloud, const PanelRule& rule, VoxelSegments& segments) {
  if (rule.inliers <= 0) return 0;
  const std::vector<Eigen::Vector4f> supports = supportPlanes(cloud, segments);
  int changed = 0;
  for (auto& s : segments)
    if (s.kind == SegmentKind::Object && isFurniturePanel(cloud, s.voxels, supports, rule)) {
      s.kind = SegmentKind::Background;
      ++changed;
    }
  return changed;
}

}  // namespace

bool panelPlane(const Cloud& cloud, const std::vector<int>& idx, double inliers, Eigen::Vector4f& plane) {
  if (inliers <= 0 || idx.size() < 3) return false;
  // Least squares, then twice on the voxels within the band of the last plane.
  plane = fitPlaneLeastSquares(cloud, idx);
  std::vector<int> in;
  auto collect = [&] {
    in.clear();
    for (int i : idx)
      if (std::abs(plane.head<3>().dot(cloud.points[i].getVector3fMap()) + plane[3]) <= kPanelBand) in.push_back(i);
  };
  for (int round = 0; round < 2; ++round) {
    collect();
    if (in.size() < 3) return false;
    plane = fitPlaneLeastSquares(cloud, in);
  }
  collect();
  return double(in.size()) >= inliers * double(idx.size());
}

bool isFurniturePanel(const Cloud& cloud, const std::vector<int>& idx, const std::vector<Eigen::Vector4f>& supports,
                      const PanelRule& rule) {
  if (rule.inliers <= 0 || idx.size() < 3 || supports.empty()) return false;
  const Eigen::Vector3f extents = axisExtents(cloud, idx);
  if (extents[2] < rule.min_length || extents[1] < rule.min_width) return false;
  Eigen::Vector4f plane;
  if (!panelPlane(cloud, idx, rule.inliers, plane)) return false;
  for (const Eigen::Vector4f& s : supports) {
    if (std::abs(plane.head<3>().dot(s.head<3>())) > kPanelPerpendicular) continue;
    for (int i : idx)
      if (std::abs(s.head<3>().dot(cloud.points[i].getVector3fMap()) + s[3]) <= kPanelBand) return true;
  }
  return false;
}

void applyPanelRule(const Cloud& cloud, const PanelRule& rule, VoxelSegments& segments, Diagnostics& diagnostics) {
  if (const int n = panelsToBackground(cloud, rule, segments))
    diagnostics.notes.push_back(std::to_string(n) + (n == 1 ? " furniture panel" : " furniture panels") + " as background");
}

}  // namespace rasor
