#include "core/segmentation/furniture_panels.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "core/geometry/hull.h"
#include "core/geometry/moments.h"
#include "core/geometry/plane.h"
#include "core/segmentation/container_rims.h"

namespace rasor {

namespace {

/// Two flat candidates lie in one plane when their normals are within about 10 deg.
constexpr float kCoplanarCos = 0.985f;
/// Closest distance (m) between two pieces of one wall cut apart by an occluder.
constexpr float kWallGap = 0.03f;

/// Turns every Object segment that is a panel on one of `supports` (the Support segments'
/// planes) into Background, the pieces of one wall included; returns how many.
int panelsToBackground(const Cloud& cloud, const PanelRule& rule, const std::vector<Eigen::Vector4f>& supports,
                       VoxelSegments& segments) {
  if (rule.inliers <= 0) return 0;
  int changed = 0;
  for (auto& s : segments)
    if (s.kind == SegmentKind::Object && isFurniturePanel(cloud, s.voxels, supports, rule)) {
      s.kind = SegmentKind::Background;
      ++changed;
    }
  return changed + wallPiecesToBackground(cloud, rule, supports, segments);
}

/// Share of a candidate's voxels below a support for UnderSupport.
constexpr double kUnderShare = 0.9;
/// Share of a candidate's voxels more than half the band below a support, for a candidate no higher
/// than the band: the support's edge.
constexpr double kEdgeShare = 0.5;
/// Percent of a candidate's voxels at either end of its height range that the edge test ignores.
constexpr std::size_t kEdgeOutliers = 10;
/// How deep (m) a support's edge reaches below its plane: a table top's thickness.
constexpr float kEdgeDepth = 0.05f;
/// How far (m) the support's edge may lie outside its hull: the near rim of a table top, which
/// the support's voxels (normal-aligned, so not the rounded rim) stop short of.
constexpr float kEdgeReach = 0.03f;
/// Smallest support (m^2, voxels times the cell area) whose underside UnderSupport judges: a
/// table, a shelf board or a floor, not the top of a box that another stands on (sci's stacked
/// surfaces), under which the box itself lies.
constexpr double kCarriedArea = 0.1;
/// What carries a support reaches up to it: its highest voxel at most this far (m) below the
/// support plane (a table top's thickness and the band). An object on a lower shelf board,
/// under the upper board but not touching it, stays an object.
constexpr float kCarrierReach = 0.1f;

}  // namespace

int wallPiecesToBackground(const Cloud& cloud, const PanelRule& rule, const std::vector<Eigen::Vector4f>& supports,
                           VoxelSegments& segments) {
  std::vector<std::size_t> flat;
  std::vector<Eigen::Vector4f> plane;
  std::vector<Eigen::Vector3f> centre;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    Eigen::Vector4f pl;
    if (segments[k].kind != SegmentKind::Object || !panelPlane(cloud, segments[k].voxels, rule.inliers, pl)) continue;
    if (pl[3] < 0) pl = -pl;         // normal towards the sensor
    if (facesSensorUp(pl)) continue;  // the tops of flat objects lying about, not a wall
    flat.push_back(k);
    plane.push_back(pl);
    centre.push_back(momentsOf(cloud, segments[k].voxels).mean.cast<float>());
  }
  // Touching pieces are two objects side by side (books on a shelf, boxes in a row), not one wall
  // that an occluder cut: the pieces of a wall lie at least kWallGap apart.
  std::vector<Eigen::AlignedBox3f> box(flat.size());
  for (std::size_t k = 0; k < flat.size(); ++k)
    for (int i : segments[flat[k]].voxels) box[k].extend(cloud.points[i].getVector3fMap());
  auto apart = [&](std::size_t fa, std::size_t fb) {
    if (box[fa].exteriorDistance(box[fb]) >= kWallGap) return true;
    const std::vector<int>& a = segments[flat[fa]].voxels;
    const std::vector<int>& b = segments[flat[fb]].voxels;
    for (int i : a)
      for (int j : b)
        if ((cloud.points[i].getVector3fMap() - cloud.points[j].getVector3fMap()).squaredNorm() < kWallGap * kWallGap)
          return false;
    return true;
  };
  std::vector<std::size_t> root(flat.size());
  for (std::size_t a = 0; a < flat.size(); ++a) root[a] = a;
  auto find = [&](std::size_t a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (std::size_t a = 0; a < flat.size(); ++a)
    for (std::size_t b = a + 1; b < flat.size(); ++b)
      if (std::abs(plane[a].head<3>().dot(plane[b].head<3>())) >= kCoplanarCos &&
          std::abs(plane[a].head<3>().dot(centre[b]) + plane[a][3]) <= kPanelBand &&
          std::abs(plane[b].head<3>().dot(centre[a]) + plane[b][3]) <= kPanelBand &&
          apart(a, b))
        root[std::max(find(a), find(b))] = std::min(find(a), find(b));
  int changed = 0;
  for (std::size_t a = 0; a < flat.size(); ++a) {
    if (find(a) != a) continue;
    std::vector<std::size_t> members;
    std::vector<int> joint;
    for (std::size_t b = 0; b < flat.size(); ++b)
      if (find(b) == a) {
        members.push_back(flat[b]);
        joint.insert(joint.end(), segments[flat[b]].voxels.begin(), segments[flat[b]].voxels.end());
      }
    if (members.size() < 2 || !isFurniturePanel(cloud, joint, supports, rule)) continue;
    for (std::size_t k : members) segments[k].kind = SegmentKind::Background;
    changed += static_cast<int>(members.size());
  }
  return changed;
}


int cropPiecesToBackground(const Cloud& voxels, const PreprocessParams& pre, VoxelSegments& segments) {
  if (!pre.crop) return 0;
  constexpr double kFlat = 0.9;
  const float reach = 1.5f * std::max(pre.leaf, 0.002f);
  int changed = 0;
  for (auto& s : segments) {
    if (s.kind != SegmentKind::Object || s.voxels.size() < 3) continue;
    int faces = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (const float bound : {pre.box_min[axis], pre.box_max[axis]}) {
        std::size_t along = 0;
        for (int v : s.voxels) along += std::abs(voxels.points[v].getVector3fMap()[axis] - bound) <= reach;
        faces += along >= 3 && double(along) >= 0.02 * double(s.voxels.size());
      }
    Eigen::Vector4f plane;
    if (faces >= 2 && panelPlane(voxels, s.voxels, kFlat, plane)) {
      s.kind = SegmentKind::Background;
      ++changed;
    }
  }
  return changed;
}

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

struct UnderSupport::Shape {
  PlaneFrame frame;
  GridHull hull;
};

UnderSupport::UnderSupport(const Cloud& cloud, std::vector<std::vector<int>> supports, std::vector<Eigen::Vector4f> planes,
                           float cell)
    : cloud_(cloud), supports_(std::move(supports)), planes_(std::move(planes)), cell_(std::max(cell, 0.005f)) {
  shapes_.resize(planes_.size());
}

UnderSupport::~UnderSupport() = default;

bool UnderSupport::operator()(const std::vector<int>& idx) {
  if (idx.empty()) return false;
  for (std::size_t k = 0; k < planes_.size() && k < supports_.size(); ++k) {
    const Eigen::Vector4f& pl = planes_[k];
    if (!facesSensorUp(pl) || double(supports_[k].size()) * cell_ * cell_ < kCarriedArea) continue;
    std::size_t below = 0, hanging = 0;
    float top = -INFINITY;
    heights_.clear();
    for (int i : idx) {
      const float h = pl.head<3>().dot(cloud_.points[i].getVector3fMap()) + pl[3];
      below += h < -kPanelBand;
      hanging += h < -0.5f * kPanelBand;
      top = std::max(top, h);
      heights_.push_back(h);
    }
    // The edge's extent without its stray voxels: seen from above, the near rim's noise lifts a
    // few voxels 2-3 cm above the plane, and the front face's jitter reaches below kEdgeDepth.
    const std::size_t cut = heights_.size() * kEdgeOutliers / 100;
    std::nth_element(heights_.begin(), heights_.begin() + cut, heights_.end());
    const float low = heights_[cut];
    std::nth_element(heights_.begin(), heights_.end() - 1 - cut, heights_.end());
    const float high = heights_[heights_.size() - 1 - cut];
    // Below the support, or hanging from it: the support's own front edge (a table top's few
    // centimetres of thickness, seen below its near side) rises no higher than the band, reaches
    // mostly below it and no deeper than kEdgeDepth; whatever stands on a support lies above
    // the plane, and a board whose top is the support reaches deeper.
    const bool under = double(below) >= kUnderShare * double(idx.size());
    const bool edge = high <= kPanelBand && low >= -kEdgeDepth && double(hanging) >= kEdgeShare * double(idx.size());
    if (!(under || edge) || top < -kCarrierReach) continue;
    if (!shapes_[k]) {
      auto shape = std::make_unique<Shape>();
      shape->frame = PlaneFrame(pl);
      std::vector<Eigen::Vector2f> uv;
      uv.reserve(supports_[k].size());
      for (int i : supports_[k]) uv.push_back(shape->frame.project(cloud_.points[i].getVector3fMap()));
      HullOptions ho;
      ho.resolution = cell_;
      ho.max_distance = kEdgeReach;  // GridHull::distance, for the support's edge
      shape->hull = GridHull(uv, ho);
      shapes_[k] = std::move(shape);
    }
    // Under the support: inside its hull. Its edge: along the hull's border, within kEdgeReach.
    const GridHull& hull = shapes_[k]->hull;
    std::size_t inside = 0;
    for (int i : idx) {
      const Eigen::Vector2f q = shapes_[k]->frame.project(cloud_.points[i].getVector3fMap());
      inside += under ? hull.contains(q) : hull.distance(q) <= kEdgeReach;
    }
    if (2 * inside >= idx.size()) return true;
  }
  return false;
}

void applyPanelRule(const Cloud& cloud, const PanelRule& rule, VoxelSegments& segments, Diagnostics& diagnostics,
                    float cell) {
  // The Support segments' least-squares planes (at least 3 voxels), normals towards the sensor.
  std::vector<std::vector<int>> supports;
  std::vector<Eigen::Vector4f> planes;
  for (const auto& s : segments)
    if (s.kind == SegmentKind::Support && s.voxels.size() >= 3) {
      Eigen::Vector4f pl = fitPlaneLeastSquares(cloud, s.voxels);
      if (pl[3] < 0) pl = -pl;
      supports.push_back(s.voxels);
      planes.push_back(pl);
    }
  if (const int n = panelsToBackground(cloud, rule, planes, segments))
    diagnostics.notes.push_back(std::to_string(n) + (n == 1 ? " furniture panel" : " furniture panels") + " as background");
  if (rule.join_rims) joinContainerRims(cloud, planes, segments, diagnostics);
  if (!rule.under_support || planes.empty()) return;
  UnderSupport under(cloud, std::move(supports), std::move(planes), cell);
  int n = 0;
  for (auto& s : segments)
    if (s.kind == SegmentKind::Object && under(s.voxels)) {
      s.kind = SegmentKind::Background;
      ++n;
    }
  if (n) diagnostics.notes.push_back(std::to_string(n) + (n == 1 ? " part" : " parts") + " under supports as background");
}

}  // namespace rasor
