#include "core/segmentation/sci.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "core/common/error.h"
#include "core/common/math.h"
#include "core/geometry/cell_index.h"
#include "core/geometry/hull.h"
#include "core/geometry/normals.h"
#include "core/geometry/plane.h"
#include "core/segmentation/factories.h"

namespace rasor {

namespace {

/// Width (m) of the ring outside an elevated surface's hull, and of the height band on either
/// side of the surface level, in which the top of an object is told from a cavity floor.
constexpr float kRingMin = 0.02f, kRingBand = 0.03f;
/// Angular sectors of that ring, and the fraction of them that must rise for a cavity floor.
constexpr int kRingSectors = 12;
constexpr float kCavitySectors = 0.75f;
/// Joining occluded parts: sample step and ray radius (m), largest gap (m), and the fraction of
/// the gap that must be hidden (an occluder's silhouette has a rim of missing depth).
constexpr float kOcclusionStep = 0.01f, kOcclusionRay = 0.015f, kMaxOccludedGap = 0.4f, kOccludedFraction = 0.6f;
/// Share of a cluster's voxels that must lie at a higher support's edge for it to be that edge.
constexpr double kSupportEdgeShare = 0.9;
/// Voxels of contact above the stack contact height needed to merge (a few stray voxels on a
/// noisy edge are not a contact).
constexpr int kMinContactVoxels = 5;

using Config = SciConfig;

/// One supporting-surface candidate.
struct Surface {
  Eigen::Vector4f coefficients;
  PlaneFrame frame;
  GridHull hull;
  std::vector<int> inliers;  ///< voxel indices within the epsilon margin
  float height = 0;          ///< up . inlier centroid (m)
  bool support = true;       ///< false: the top of an object standing on a lower surface
};

/// Union-find over object clusters.
class Groups {
 public:
  explicit Groups(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the smaller index leads: deterministic
  }

 private:
  std::vector<int> parent_;
};

/// Up vector as `up_source` says; the note says where it came from.
Eigen::Vector3f findUp(const Scan& scan, const Cloud& cloud, const Config& c, std::vector<std::string>& notes) {
  const Eigen::Vector3f prior = upFromOrientation(c.sensor_pitch, c.sensor_roll);
  if (c.up_source == Config::Up::Scan || (c.up_source == Config::Up::Auto && scan.up_known)) {
    notes.push_back("up from the scan");
    return scan.up.normalized();
  }
  if (c.up_source == Config::Up::Orientation) {
    notes.push_back("up from sensor pitch/roll");
    return prior;
  }
  RansacOptions o;
  o.distance = c.eps;
  o.iterations = c.iterations;
  o.seed = c.seed;
  o.axis = prior;
  o.max_angle = static_cast<float>(c.up_search_angle * kDegToRad);
  const PlaneFit dominant = ransacPlane(cloud, {}, o);
  if (!dominant.valid()) {
    notes.push_back("no dominant plane found; up from sensor pitch/roll");
    return prior;
  }
  notes.push_back("up from the dominant plane");
  return dominant.coefficients.head<3>().normalized();
}

/// Planar-point clusters: the second voxel grid over the up-facing voxels, clustered with a
/// height condition. `members[c]` are the fine voxels of cluster c.
struct PlanarClusters {
  Cloud::Ptr coarse{new Cloud};
  std::vector<std::vector<int>> clusters;  ///< coarse indices
  std::vector<std::vector<int>> members;   ///< fine (voxel) indices
};

PlanarClusters clusterPlanar(const Cloud& cloud, const std::vector<int>& planar, const Eigen::Vector3f& up,
                             const Config& c) {
  PlanarClusters out;
  if (planar.empty()) return out;
  // Second voxel grid: average the planar voxels into cells of edge plane_leaf.
  const float inv = 1.f / c.plane_leaf;
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(planar.size());
  auto coord = [&](float v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF;
  };
  for (int i : planar) {
    const auto& p = cloud.points[i];
    keyed.emplace_back((coord(p.z) << 42) | (coord(p.y) << 21) | coord(p.x), i);
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> coarse_of(cloud.size(), -1);
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; b < keyed.size() && keyed[b].first == keyed[a].first; ++b) {
      sum += cloud.points[keyed[b].second].getVector3fMap().cast<double>();
      coarse_of[keyed[b].second] = static_cast<int>(out.coarse->size());
    }
    PointT q;
    q.getVector3fMap() = (sum / static_cast<double>(b - a)).cast<float>();
    q.rgba = 0xFFFFFFFF;
    out.coarse->push_back(q);
    a = b;
  }
  const Cloud& coarse = *out.coarse;
  std::vector<int> all(coarse.size());
  std::iota(all.begin(), all.end(), 0);
  // Neighbouring cells of one up-facing surface are at nearly the same height; a step (the top
  // of a box lying on another) separates surfaces even where they are close.
  out.clusters = cellClustersWhere(coarse, all, c.plane_tolerance, c.plane_min_size, std::numeric_limits<int>::max(),
                                   [&](int a, int b) {
                                     const Eigen::Vector3f d = coarse.points[a].getVector3fMap() - coarse.points[b].getVector3fMap();
                                     return std::abs(up.dot(d)) <= c.plane_step;
                                   });
  std::vector<int> cluster_of(coarse.size(), -1);
  for (std::size_t k = 0; k < out.clusters.size(); ++k)
    for (int j : out.clusters[k]) cluster_of[j] = static_cast<int>(k);
  out.members.resize(out.clusters.size());
  for (int i : planar)
    if (const int k = cluster_of[coarse_of[i]]; k >= 0) out.members[k].push_back(i);
  return out;
}

/// One RANSAC plane per planar cluster, its epsilon-margin inliers and their hull, in
/// ascending height.
std::vector<Surface> fitSurfaces(const Cloud& cloud, const PlanarClusters& pc, const Eigen::Vector3f& up,
                                 const Config& c) {
  std::vector<Surface> surfaces;
  std::vector<Eigen::Vector2f> uv, over, under;
  for (std::size_t k = 0; k < pc.clusters.size(); ++k) {
    RansacOptions o;
    o.distance = c.eps;
    o.iterations = c.iterations;
    o.seed = c.seed + static_cast<std::uint32_t>(k) + 1;
    o.axis = up;
    o.max_angle = c.gamma;
    const PlaneFit fit = ransacPlane(*pc.coarse, pc.clusters[k], o);
    if (!fit.valid()) continue;
    Surface s;
    s.coefficients = fit.coefficients;
    s.frame = PlaneFrame(fit.coefficients);
    uv.clear();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : pc.members[k]) {
      const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
      if (std::abs(s.frame.height(p)) > c.eps) continue;
      s.inliers.push_back(i);
      uv.push_back(s.frame.project(p));  // exact 2-D plane coordinates: y is zeroed, not rounded off
      centroid += p.cast<double>();
    }
    if (s.inliers.size() < 3) continue;
    s.height = up.dot((centroid / static_cast<double>(s.inliers.size())).cast<float>());
    over.clear();
    under.clear();
    if (c.hull.extension > 0.f)
      for (const auto& q : cloud.points) {
        const Eigen::Vector3f p = q.getVector3fMap();
        const float h = s.frame.height(p);
        if (h > c.h_min && h <= c.h_max) over.push_back(s.frame.project(p));
        else if (h < -c.eps) under.push_back(s.frame.project(p));
      }
    s.hull = GridHull(uv, over, under, c.hull);
    surfaces.push_back(std::move(s));
  }
  // Ties by first inlier, so the order never depends on the sort algorithm.
  std::sort(surfaces.begin(), surfaces.end(), [](const Surface& a, const Surface& b) {
    return a.height != b.height ? a.height < b.height : a.inliers.front() < b.inliers.front();
  });
  return surfaces;
}

bool inPrism(const Surface& s, const Eigen::Vector3f& p, const Config& c) {
  const float h = s.frame.height(p);
  return h > c.h_min && h <= c.h_max && s.hull.contains(s.frame.project(p));
}

/// True when the ring around an elevated surface mostly rises (a cavity floor, like the inside
/// of a bowl) instead of falling away (the top of an object). Votes are taken per angular
/// sector, so an object standing on one side of a top, which rises there, does not outvote the
/// edges falling away everywhere else.
bool isCavityFloor(const Surface& s, const Cloud& cloud, const Config& c) {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  for (int v : s.inliers) centre += s.frame.project(cloud.points[v].getVector3fMap());
  centre /= static_cast<float>(s.inliers.size());
  int rising[kRingSectors] = {}, falling[kRingSectors] = {};
  for (const auto& q : cloud.points) {
    const Eigen::Vector3f p = q.getVector3fMap();
    const float h = s.frame.height(p);
    if (h > c.h_min + kRingBand || h < -c.eps - kRingBand || (h >= -c.eps && h <= c.h_min)) continue;
    const Eigen::Vector2f uv = s.frame.project(p);
    const float d = s.hull.distance(uv);
    if (!(d > 0.f && d <= c.ring)) continue;
    const double angle = std::atan2(uv.y() - centre.y(), uv.x() - centre.x());
    const int sector = std::clamp(static_cast<int>((angle + kPi) / (2 * kPi) * kRingSectors), 0, kRingSectors - 1);
    ++(h > c.h_min ? rising : falling)[sector];
  }
  int rising_sectors = 0, seen = 0;
  for (int k = 0; k < kRingSectors; ++k) {
    if (rising[k] + falling[k] == 0) continue;
    ++seen;
    rising_sectors += rising[k] > falling[k] ? 1 : 0;
  }
  return seen > 0 && rising_sectors >= kCavitySectors * seen;
}

/// Marks object tops (small surfaces inside a lower surface's prism) and drops cavity floors.
void classifySurfaces(std::vector<Surface>& surfaces, const Cloud& cloud, const Config& c) {
  for (std::size_t j = 0; j < surfaces.size(); ++j) {
    Surface& s = surfaces[j];
    if (s.hull.coreArea() >= c.top_area) continue;
    for (std::size_t i = 0; i < j && s.support; ++i) {
      std::size_t inside = 0;
      for (int v : s.inliers) inside += inPrism(surfaces[i], cloud.points[v].getVector3fMap(), c) ? 1 : 0;
      if (2 * inside >= s.inliers.size()) s.support = false;
    }
  }
  std::vector<Surface> kept;
  kept.reserve(surfaces.size());
  for (auto& s : surfaces)
    if (s.support || !isCavityFloor(s, cloud, c)) kept.push_back(std::move(s));
  surfaces.swap(kept);
}

/// Hierarchical cropping: each voxel goes to the highest surface that claims it, either by its
/// prism (object space, heights (h_min, h_max]) or, for supports, by its surface band
/// [-epsilon, h_min]. So a lower surface never sees what a higher one claimed.
void cropHierarchically(const std::vector<Surface>& surfaces, const Cloud& cloud, const Config& c,
                        std::vector<std::vector<int>>& space, std::vector<std::vector<int>>& band) {
  const std::size_t m = surfaces.size();
  space.assign(m, {});
  band.assign(m, {});
  for (std::size_t v = 0; v < cloud.size(); ++v) {
    const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
    for (std::size_t k = m; k-- > 0;) {
      const Surface& s = surfaces[k];
      const float h = s.frame.height(p);
      if (h > c.h_max || h < -c.eps || (h <= c.h_min && !s.support)) continue;
      if (!s.hull.contains(s.frame.project(p))) continue;
      (h > c.h_min ? space[k] : band[k]).push_back(static_cast<int>(v));
      break;
    }
  }
}

/// True when a cluster is the edge of a higher support rather than an object: nearly all of it
/// lies just below that support's level (within its thickness) and under or at its hull. The
/// front face of a shelf board stands in the prism of the surface below and is not an object.
bool isSupportEdge(const Cloud& cloud, const std::vector<int>& cluster, const Surface& higher, const Config& c) {
  if (!higher.support || c.thickness <= 0.f) return false;
  std::size_t under = 0;
  for (int v : cluster) {
    const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
    const float h = higher.frame.height(p);
    if (h > c.eps || h < -c.thickness) continue;
    const Eigen::Vector2f uv = higher.frame.project(p);
    under += higher.hull.contains(uv) || higher.hull.distance(uv) <= c.ring ? 1 : 0;
  }
  return under >= kSupportEdgeShare * cluster.size();
}

/// An object top splits what stands on it from the object below only where the two meet at the
/// top's level (a box on a box). A cluster above a top that touches a lower cluster higher up
/// belongs to it (a neighbour cut by the hull margin, the walls of a pot above its floor).
void mergeContacts(const Cloud& cloud, const std::vector<Surface>& surfaces, const std::vector<std::vector<int>>& objects,
                   const std::vector<int>& object_surface, const Config& c, Groups& groups) {
  std::vector<int> object_of(cloud.size(), -1), members;
  for (std::size_t o = 0; o < objects.size(); ++o)
    for (int v : objects[o]) {
      object_of[v] = static_cast<int>(o);
      members.push_back(v);
    }
  const CellIndex index(cloud, members, c.object_tolerance);
  std::vector<int> touching(objects.size()), last(objects.size(), -1);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const Surface& top = surfaces[object_surface[o]];
    if (top.support) continue;
    std::fill(touching.begin(), touching.end(), 0);
    for (int v : objects[o]) {
      const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
      if (top.frame.height(p) <= c.h_min + c.contact) continue;
      index.forRadius(p, c.object_tolerance, [&](int u) {
        const int other = object_of[u];
        if (other < 0 || last[other] == v || surfaces[object_surface[other]].height >= top.height) return;
        last[other] = v;  // each voxel of o counts once per neighbouring object
        ++touching[other];
      });
    }
    for (std::size_t other = 0; other < objects.size(); ++other)
      if (touching[other] >= kMinContactVoxels) groups.join(static_cast<int>(o), static_cast<int>(other));
  }
}

/// True when the straight gap between the closest points of two point sets (the tops of two
/// clusters) is hidden from the sensor at the origin: nearly every sample on it has a point of
/// some third cluster or surface nearer on its ray.
bool hiddenBetween(const Cloud& cloud, const std::vector<int>& top_a, const std::vector<int>& top_b,
                   const std::vector<int>& object_a, const std::vector<int>& object_b) {
  const std::size_t stride_a = std::max<std::size_t>(1, top_a.size() / 200);
  const std::size_t stride_b = std::max<std::size_t>(1, top_b.size() / 200);
  float best = INFINITY;
  Eigen::Vector3f pa = Eigen::Vector3f::Zero(), pb = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < top_a.size(); i += stride_a)
    for (std::size_t j = 0; j < top_b.size(); j += stride_b) {
      const Eigen::Vector3f a = cloud.points[top_a[i]].getVector3fMap(), b = cloud.points[top_b[j]].getVector3fMap();
      const float d = (a - b).squaredNorm();
      if (d < best) {
        best = d;
        pa = a;
        pb = b;
      }
    }
  const float gap = std::sqrt(best);
  if (!(gap > 2 * kOcclusionStep) || gap > kMaxOccludedGap) return false;
  std::vector<char> excluded(cloud.size(), 0);
  for (int v : object_a) excluded[v] = 1;
  for (int v : object_b) excluded[v] = 1;
  const int samples = static_cast<int>(gap / kOcclusionStep);
  int hidden = 0;
  for (int s = 1; s < samples; ++s) {
    const Eigen::Vector3f x = pa + (pb - pa) * (static_cast<float>(s) / samples);
    const float range = x.norm();
    const Eigen::Vector3f dir = x / range;
    bool found = false;
    for (std::size_t v = 0; v < cloud.size() && !found; ++v) {
      if (excluded[v]) continue;
      const Eigen::Vector3f q = cloud.points[v].getVector3fMap();
      const float t = q.dot(dir);
      found = t > 0.f && t < range - kOcclusionStep && q.squaredNorm() - t * t < kOcclusionRay * kOcclusionRay;
    }
    hidden += found ? 1 : 0;
  }
  return hidden >= kOccludedFraction * (samples - 1);
}

/// One object hidden in the middle by a nearer one shows up as two clusters whose tops are the
/// same plane. When everything between the two tops is hidden from the sensor by something
/// nearer, nothing contradicts them being one object: join them.
void joinOccludedParts(const Cloud& cloud, const std::vector<Surface>& surfaces,
                       const std::vector<std::vector<int>>& objects, const std::vector<int>& object_surface,
                       const Config& c, Groups& groups) {
  std::vector<int> object_of(cloud.size(), -1);
  for (std::size_t o = 0; o < objects.size(); ++o)
    for (int v : objects[o]) object_of[v] = static_cast<int>(o);
  // The object each top belongs to: the cluster holding most of its inliers.
  const std::size_t m = surfaces.size();
  std::vector<int> owner(m, -1), votes(objects.size());
  for (std::size_t k = 0; k < m; ++k) {
    if (surfaces[k].support) continue;
    std::fill(votes.begin(), votes.end(), 0);
    for (int v : surfaces[k].inliers) {
      const int o = object_of[v];
      if (o >= 0 && (++votes[o] > (owner[k] >= 0 ? votes[owner[k]] : 0))) owner[k] = o;
    }
  }
  const float cos_max = std::cos(0.5f * c.gamma);
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b) {
      const int oa = owner[a], ob = owner[b];
      if (oa < 0 || ob < 0 || groups.find(oa) == groups.find(ob) || object_surface[oa] != object_surface[ob]) continue;
      const Surface& ta = surfaces[a];
      const Surface& tb = surfaces[b];
      if (std::abs(ta.height - tb.height) > c.eps || ta.frame.normal().dot(tb.frame.normal()) < cos_max) continue;
      if (hiddenBetween(cloud, ta.inliers, tb.inliers, objects[oa], objects[ob])) groups.join(oa, ob);
    }
}

}  // namespace

Eigen::Vector3f upFromOrientation(double pitch_deg, double roll_deg) {
  const double t = pitch_deg * kDegToRad, r = roll_deg * kDegToRad;
  return Eigen::Vector3d(std::cos(t) * std::sin(r), -std::cos(t) * std::cos(r), -std::sin(t)).cast<float>().normalized();
}

namespace {

ParameterBinding<SciConfig> sciBinding() {
  using C = SciConfig;
  ParameterBinding<C> b;
  b.choice(&C::up_source, "up_source", "Up vector", {{"auto", C::Up::Auto}, {"scan", C::Up::Scan}, {"orientation", C::Up::Orientation}, {"dominant_plane", C::Up::DominantPlane}}, "auto",
              "Where the up vector comes from: the scan when it knows it, else the dominant plane (auto); the scan's "
      "stored up (scan); the sensor pitch and roll (orientation); or always the dominant plane.")
      .number(&C::sensor_pitch, "sensor_pitch", "Sensor pitch", "deg", -90, 90, 1, 0,
              "Downward tilt of the sensor; gives up for 'orientation' and the search axis for the dominant plane.")
      .number(&C::sensor_roll, "sensor_roll", "Sensor roll", "deg", -90, 90, 1, 0,
              "Roll of the sensor about its viewing axis; positive tilts up towards the sensor's +x.")
      .number(&C::up_search_angle, "up_search_angle", "Dominant plane search cone", "deg", 1, 90, 1, 60,
              "The dominant plane's normal must lie within this angle of the pitch/roll up vector.")
      .number(&C::normal_k, "normal_k", "Normal neighbours", "points", 3, 26, 1, 8,
              "Normals are fitted to this many nearest voxels (the voxel itself included).")
      .number(&C::normal_angle, "normal_angle", "Normal angle (gamma)", "deg", 1, 90, 1, 30,
              "Voxels whose normal deviates less than this from up are planar-surface candidates.")
      .number(&C::plane_leaf, "plane_leaf", "Plane voxel size", "m", 0.005, 0.1, 0.005, 0.02,
              "Edge of the second voxel grid over the planar candidates (thesis: 2-4 cm).")
      .number(&C::plane_tolerance, "plane_cluster_tolerance", "Plane cluster tolerance", "m", 0.01, 0.5, 0.005, 0.05,
              "Planar candidates closer than this form one surface (thesis: 5-15 cm).")
      .number(&C::plane_step, "plane_height_tolerance", "Plane step height", "m", 0.002, 0.5, 0.001, 0.02,
              "Neighbouring planar candidates further apart than this along up belong to different surfaces.")
      .number(&C::plane_min_size, "plane_min_size", "Minimum plane size", "cells", 3, 100000, 1, 30,
              "Surfaces with fewer cells of the plane voxel grid are dropped.")
      .number(&C::eps, "plane_epsilon", "Plane margin (epsilon)", "m", 0.002, 0.1, 0.001, 0.015,
              "RANSAC inlier distance and the margin around each plane that counts as its surface.")
      .number(&C::iterations, "ransac_iterations", "RANSAC iterations", "", 10, 5000, 10, 100,
              "Plane hypotheses tried per surface.")
      .number([](C& c) -> float& { return c.hull.resolution; }, "hull_resolution", "Hull resolution", "m", 0.002, 0.1, 0.001, 0.01,
              "Cell edge of the grid on which each surface's concave hull is computed.")
      .number([](C& c) -> float& { return c.hull.alpha; }, "hull_alpha", "Hull concavity radius", "m", 0, 1, 0.005, 0.05,
              "Gaps and concavities narrower than about twice this are closed; wider notches stay out of the hull.")
      .flag([](C& c) -> bool& { return c.hull.fill_holes; }, "hull_fill_holes", "Fill hull holes", true,
            "Treat enclosed holes of a surface (object footprints and the table they hide) as surface.")
      .number(&C::h_min, "h_min", "Prism bottom (h_min)", "m", 0, 0.2, 0.001, 0.01,
              "Points less than this above a surface belong to the surface, not to objects.")
      .number(&C::h_max, "h_max", "Prism top (h_max)", "m", 0.01, 3, 0.01, 0.5,
              "Points more than this above a surface are not its objects.")
      .number([](C& c) -> float& { return c.hull.extension; }, "hull_extension", "Hull occlusion extension", "m", 0, 1, 0.01, 0.2,
              "Extend each hull up to this far under objects standing on it where nothing is seen below the surface "
           "(the surface hidden under a stacked box); 0 = off.")
      .number([](C& c) -> float& { return c.hull.margin; }, "hull_margin", "Hull margin", "m", 0, 0.2, 0.001, 0.05,
              "Each hull is widened by this much, so faces flush with a surface's edge count as standing on it.")
      .number(&C::top_area, "object_top_max_area", "Largest object top", "m^2", 0, 10, 0.005, 0.1,
              "A surface smaller than this standing inside a lower surface's prism is the top of an object: it "
           "still claims the space above it (splitting stacked objects) but stays part of the object.")
      .number(&C::thickness, "support_thickness", "Support thickness", "m", 0, 0.2, 0.005, 0.05,
              "A cluster lying within this distance below a higher support, at its hull, is that support's edge "
           "(the front face of a shelf board), not an object; 0 turns the test off.")
      .number(&C::contact, "stack_contact_height", "Stack contact height", "m", 0, 0.5, 0.005, 0.04,
              "A cluster above an object top that touches the object below higher than this above the top is "
           "merged with it (pots and bowls), else it is a separate, stacked object.")
      .flag(&C::join_occluded, "join_occluded", "Join occluded parts", true,
            "Join two clusters whose tops are one plane when the gap between them is hidden behind a nearer object.")
      .number(&C::object_tolerance, "object_tolerance", "Object cluster tolerance", "m", 0.005, 0.2, 0.001, 0.02,
              "Points above a surface closer than this are one object.")
      .number(&C::object_min, "object_min_size", "Minimum object size", "voxels", 1, 100000, 1, 50,
              "Smaller object clusters are dropped as noise.")
      .number(&C::object_max, "object_max_size", "Maximum cluster size", "voxels", 1, 10000000, 100, 1000000,
              "Larger object clusters (before the merges across surfaces) are dropped.")
      .number(&C::seed, "seed", "Random seed", "", 0, 1000000, 1, 1,
              "Seed of the RANSAC samplers.")
      .derive([](C& c) {
        c.gamma = static_cast<float>(c.normal_angle * kDegToRad);
        c.ring = std::max(c.hull.margin, kRingMin);
        c.hull.max_distance = c.ring;
      })
      .rule("h_min", [](const C& c) -> std::string {
        if (c.h_min < c.h_max) return "";
        return "h_min (" + std::to_string(c.h_min) + " m) must be below h_max (" + std::to_string(c.h_max) + " m)";
      })
      .rule("object_min_size", [](const C& c) -> std::string {
        return c.object_min > c.object_max ? "object_min_size must not exceed object_max_size" : "";
      });
  bindObjectLimits(b, &C::limits);
  bindPanelRule(b, &C::panels);
  return b;
}

}  // namespace

SciSegmenter::SciSegmenter() : AlgorithmSegmenter(sciBinding()) {}

VoxelSegments SciSegmenter::segmentVoxels(VoxelFrame& frame, const SciConfig& c) const {
  const Cloud& cloud = frame.cloud();
  if (cloud.size() < 3) return {};

  // Isolating planar points: normals of the k nearest voxels within gamma of up.
  const Eigen::Vector3f up = findUp(frame.scan, cloud, c, frame.diagnostics.notes);
  frame.stage("up", 0.2);
  // The same for every set of a sweep that keeps up, k and gamma (see DerivedCache).
  const float cell = frame.preprocess.leaf > 0.f ? frame.preprocess.leaf : 0.01f;
  const auto up_facing_ptr = frame.pre.derived->get<std::vector<std::uint8_t>>(
      "sci.facing_up " + DerivedCache::key(up.x()) + " " + DerivedCache::key(up.y()) + " " + DerivedCache::key(up.z()) + " " +
          std::to_string(c.normal_k) + " " + DerivedCache::key(cell) + " " + DerivedCache::key(c.gamma),
      [&] { return facingUp(cloud, up, c.normal_k, cell, c.gamma); });
  const auto& up_facing = *up_facing_ptr;
  std::vector<int> planar;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (up_facing[i]) planar.push_back(static_cast<int>(i));
  frame.stage("normals", 0.4);

  // Plane models and shapes.
  const PlanarClusters pc = clusterPlanar(cloud, planar, up, c);
  frame.stage("plane clusters", 0.5);
  std::vector<Surface> surfaces = fitSurfaces(cloud, pc, up, c);
  classifySurfaces(surfaces, cloud, c);
  frame.stage("plane models", 0.7);

  // Cropping.
  std::vector<std::vector<int>> space, band;
  cropHierarchically(surfaces, cloud, c, space, band);
  frame.stage("crop", 0.75);

  // Objects: Euclidean clusters of each surface's space, then the merges across spaces.
  std::vector<std::vector<int>> objects;
  std::vector<int> object_surface;
  for (std::size_t k = 0; k < surfaces.size(); ++k)
    for (auto& cl : cellClusters(cloud, space[k], c.object_tolerance, c.object_min, c.object_max)) {
      std::size_t edge_of = surfaces.size();
      for (std::size_t j = k + 1; j < surfaces.size() && edge_of == surfaces.size(); ++j)
        if (isSupportEdge(cloud, cl, surfaces[j], c)) edge_of = j;
      if (edge_of < surfaces.size()) {
        band[edge_of].insert(band[edge_of].end(), cl.begin(), cl.end());
        continue;
      }
      objects.push_back(std::move(cl));
      object_surface.push_back(static_cast<int>(k));
    }
  Groups groups(objects.size());
  mergeContacts(cloud, surfaces, objects, object_surface, c, groups);
  if (c.join_occluded) joinOccludedParts(cloud, surfaces, objects, object_surface, c, groups);

  // Supports are background segments; each object group one candidate.
  VoxelSegments out;
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    if (!surfaces[k].support || band[k].empty()) continue;
    out.push_back({std::move(band[k]), SegmentKind::Support});
  }
  std::vector<int> slot(objects.size(), -1);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const int g = groups.find(static_cast<int>(o));
    if (slot[g] < 0) {
      slot[g] = static_cast<int>(out.size());
      out.push_back({{}, SegmentKind::Object});
    }
    auto& dst = out[slot[g]].voxels;
    dst.insert(dst.end(), objects[o].begin(), objects[o].end());
  }
  applyObjectLimits(cloud, c.limits, out);
  applyPanelRule(cloud, c.panels, out, frame.diagnostics, frame.preprocess.leaf);
  frame.stage("objects", 0.9);

  for (const Surface& s : surfaces) {
    PlaneDiagnostic d;
    d.coefficients = s.coefficients;
    d.inliers = static_cast<int>(s.inliers.size());
    d.height = s.height;
    for (const auto& ring : s.hull.rings()) {
      std::vector<Eigen::Vector3f> r3;
      r3.reserve(ring.size());
      for (const auto& uv : ring) r3.push_back(s.frame.lift(uv));
      d.hull_rings.push_back(std::move(r3));
    }
    frame.diagnostics.planes.push_back(std::move(d));
    char note[160];
    std::snprintf(note, sizeof note, "plane at %.3f m: %s, %d inliers, %.3f m^2", s.height,
                  s.support ? "support" : "object top", static_cast<int>(s.inliers.size()), s.hull.coreArea());
    frame.diagnostics.notes.push_back(note);
  }
  return out;
}

std::unique_ptr<Segmenter> makeSciSegmenter() { return std::make_unique<SciSegmenter>(); }

}  // namespace rasor
