#include "core/segmentation/sci.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/timer.h"
#include "core/geometry/cell_index.h"
#include "core/geometry/hull.h"
#include "core/geometry/normals.h"
#include "core/geometry/plane.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/factories.h"

namespace rasor {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
/// Width (m) of the ring outside an elevated surface's hull, and of the height band on either
/// side of the surface level, in which a top is told from a cavity floor.
constexpr float kRingMin = 0.02f, kRingBand = 0.03f;
/// Angular sectors of that ring, and the fraction of them that must rise for a cavity floor.
constexpr int kRingSectors = 12;
constexpr float kCavitySectors = 0.75f;
/// Joining occluded parts: sample step and ray radius (m), largest gap (m), and the fraction of
/// the gap that must be hidden (the occluder's silhouette has a rim of missing depth).
constexpr float kOcclusionStep = 0.01f, kOcclusionRay = 0.015f, kMaxOccludedGap = 0.4f, kOccludedFraction = 0.6f;
/// Voxels of contact above the stack contact height needed to merge (a few stray voxels on a
/// noisy edge are not a contact).
constexpr int kMinContactVoxels = 5;

ParameterSpec spec(const char* key, const char* label, const char* unit, ParamType type, double min, double max,
                   double step, double def, const char* help) {
  ParameterSpec s;
  s.key = key; s.label = label; s.unit = unit; s.type = type;
  s.min = min; s.max = max; s.step = step; s.default_number = def; s.help = help;
  return s;
}

/// One supporting-surface candidate.
struct Surface {
  Eigen::Vector4f coefficients;
  PlaneFrame frame;
  GridHull hull;
  std::vector<int> inliers;  ///< voxel indices within the epsilon margin
  float height = 0;          ///< up . inlier centroid (m)
  bool support = true;       ///< false: the top of an object standing on a lower surface
};

/// Second voxel grid: averages the given points into cells of edge `leaf`. Returns the coarse
/// cloud; `cell_of[i]` is the coarse index of cloud point i (or -1 when not in `indices`).
Cloud::Ptr coarseGrid(const Cloud& cloud, const std::vector<int>& indices, float leaf, std::vector<int>& cell_of) {
  cell_of.assign(cloud.size(), -1);
  Cloud::Ptr out(new Cloud);
  if (indices.empty()) return out;
  const float inv = 1.f / leaf;
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(indices.size());
  for (int i : indices) {
    const auto& p = cloud.points[i];
    const auto c = [&](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF; };
    keyed.emplace_back((c(p.z) << 42) | (c(p.y) << 21) | c(p.x), i);
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (b < keyed.size() && keyed[b].first == keyed[a].first) {
      sum += cloud.points[keyed[b].second].getVector3fMap().cast<double>();
      cell_of[keyed[b].second] = static_cast<int>(out->size());
      ++b;
    }
    PointT q;
    q.getVector3fMap() = (sum / static_cast<double>(b - a)).cast<float>();
    q.rgba = 0xFFFFFFFF;
    out->push_back(q);
    a = b;
  }
  return out;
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

}  // namespace

Eigen::Vector3f upFromOrientation(double pitch_deg, double roll_deg) {
  const double t = pitch_deg * kDegToRad, r = roll_deg * kDegToRad;
  return Eigen::Vector3d(std::cos(t) * std::sin(r), -std::cos(t) * std::cos(r), -std::sin(t)).cast<float>().normalized();
}

SciSegmenter::SciSegmenter() {
  ParameterSpec up_source;
  up_source.key = "up_source";
  up_source.label = "Up vector";
  up_source.type = ParamType::Choice;
  up_source.choices = {"auto", "scan", "orientation", "dominant_plane"};
  up_source.default_choice = "auto";
  up_source.help =
      "Where the up vector comes from: the scan when it knows it, else the dominant plane (auto); the scan's "
      "stored up (scan); the sensor pitch and roll (orientation); or always the dominant plane.";
  schema_ = ParameterSchema(preprocessSpecs());
  schema_.append({
      up_source,
      spec("sensor_pitch", "Sensor pitch", "deg", ParamType::Double, -90, 90, 1, 0,
           "Downward tilt of the sensor; gives up for 'orientation' and the search axis for the dominant plane."),
      spec("sensor_roll", "Sensor roll", "deg", ParamType::Double, -90, 90, 1, 0,
           "Roll of the sensor about its viewing axis; positive tilts up towards the sensor's +x."),
      spec("up_search_angle", "Dominant plane search cone", "deg", ParamType::Double, 1, 90, 1, 60,
           "The dominant plane's normal must lie within this angle of the pitch/roll up vector."),
      spec("normal_k", "Normal neighbours", "points", ParamType::Int, 3, 26, 1, 8,
           "Normals are fitted to this many nearest voxels (the voxel itself included)."),
      spec("normal_angle", "Normal angle (gamma)", "deg", ParamType::Double, 1, 90, 1, 20,
           "Voxels whose normal deviates less than this from up are planar-surface candidates."),
      spec("plane_leaf", "Plane voxel size", "m", ParamType::Double, 0.005, 0.1, 0.005, 0.02,
           "Edge of the second voxel grid over the planar candidates (thesis: 2-4 cm)."),
      spec("plane_cluster_tolerance", "Plane cluster tolerance", "m", ParamType::Double, 0.01, 0.5, 0.005, 0.05,
           "Planar candidates closer than this form one surface (thesis: 5-15 cm)."),
      spec("plane_height_tolerance", "Plane step height", "m", ParamType::Double, 0.002, 0.5, 0.001, 0.02,
           "Neighbouring planar candidates further apart than this along up belong to different surfaces."),
      spec("plane_min_size", "Minimum plane size", "cells", ParamType::Int, 3, 100000, 1, 30,
           "Surfaces with fewer cells of the plane voxel grid are dropped."),
      spec("plane_epsilon", "Plane margin (epsilon)", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.015,
           "RANSAC inlier distance and the margin around each plane that counts as its surface."),
      spec("ransac_iterations", "RANSAC iterations", "", ParamType::Int, 10, 5000, 10, 200,
           "Plane hypotheses tried per surface."),
      spec("hull_resolution", "Hull resolution", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.01,
           "Cell edge of the grid on which each surface's concave hull is computed."),
      spec("hull_alpha", "Hull concavity radius", "m", ParamType::Double, 0, 1, 0.005, 0.05,
           "Gaps and concavities narrower than about twice this are closed; wider notches stay out of the hull."),
      spec("hull_fill_holes", "Fill hull holes", "", ParamType::Bool, 0, 1, 1, 1,
           "Treat enclosed holes of a surface (object footprints and the table they hide) as surface."),
      spec("h_min", "Prism bottom (h_min)", "m", ParamType::Double, 0, 0.2, 0.001, 0.015,
           "Points less than this above a surface belong to the surface, not to objects."),
      spec("h_max", "Prism top (h_max)", "m", ParamType::Double, 0.01, 3, 0.01, 0.5,
           "Points more than this above a surface are not its objects."),
      spec("hull_extension", "Hull occlusion extension", "m", ParamType::Double, 0, 1, 0.01, 0.3,
           "Extend each hull up to this far under objects standing on it where nothing is seen below the surface "
           "(the surface hidden under a stacked box); 0 = off."),
      spec("hull_margin", "Hull margin", "m", ParamType::Double, 0, 0.2, 0.001, 0.015,
           "Each hull is widened by this much, so faces flush with a surface's edge count as standing on it."),
      spec("object_top_max_area", "Largest object top", "m^2", ParamType::Double, 0, 10, 0.005, 0.1,
           "A surface smaller than this standing inside a lower surface's prism is the top of an object: it "
           "still claims the space above it (splitting stacked objects) but stays part of the object."),
      spec("stack_contact_height", "Stack contact height", "m", ParamType::Double, 0, 0.5, 0.005, 0.03,
           "A cluster above an object top that touches the object below higher than this above the top is "
           "merged with it (pots and bowls), else it is a separate, stacked object."),
      spec("join_occluded", "Join occluded parts", "", ParamType::Bool, 0, 1, 1, 1,
           "Join two clusters whose tops are one plane when the gap between them is hidden behind a nearer object."),
      spec("object_tolerance", "Object cluster tolerance", "m", ParamType::Double, 0.005, 0.2, 0.001, 0.02,
           "Points above a surface closer than this are one object."),
      spec("object_min_size", "Minimum object size", "voxels", ParamType::Int, 1, 100000, 1, 50,
           "Smaller object clusters are dropped as noise."),
      spec("object_max_size", "Maximum object size", "voxels", ParamType::Int, 1, 10000000, 100, 1000000,
           "Larger object clusters are dropped."),
      spec("seed", "Random seed", "", ParamType::Int, 0, 1000000, 1, 1, "Seed of the RANSAC samplers."),
  });
}

Segmentation SciSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  auto report = [&](double f, const char* stage) {
    if (progress) {
      progress->report(f, stage);
      progress->check();
    }
  };
  Stopwatch sw;
  const PreprocessParams pp = preprocessParams(params);
  const Preprocessed pre = preprocess(*scan.cloud, pp);
  result.addTiming("preprocess", sw.lap());
  report(0.1, "preprocess");
  const Cloud& cloud = *pre.cloud;
  const std::size_t n = cloud.size();
  if (n < 3) {
    result.finalizeLabels(scan.cloud->size());
    return result;
  }

  const float eps = static_cast<float>(params.number("plane_epsilon"));
  const float gamma = static_cast<float>(params.number("normal_angle") * kDegToRad);
  const std::uint32_t seed = static_cast<std::uint32_t>(params.integer("seed"));
  const int iterations = params.integer("ransac_iterations");

  // --- Up vector --------------------------------------------------------------------------------
  const std::string& source = params.choice("up_source");
  const Eigen::Vector3f prior = upFromOrientation(params.number("sensor_pitch"), params.number("sensor_roll"));
  Eigen::Vector3f up = prior;
  if (source == "scan" || (source == "auto" && scan.up_known)) {
    up = scan.up.normalized();
    result.diagnostics.notes.push_back("up from the scan");
  } else if (source == "orientation") {
    result.diagnostics.notes.push_back("up from sensor pitch/roll");
  } else {
    RansacOptions o;
    o.distance = eps;
    o.iterations = iterations;
    o.seed = seed;
    o.axis = prior;
    o.max_angle = static_cast<float>(params.number("up_search_angle") * kDegToRad);
    const PlaneFit dominant = ransacPlane(cloud, {}, o);
    if (dominant.valid()) {
      up = dominant.coefficients.head<3>().normalized();
      result.diagnostics.notes.push_back("up from the dominant plane");
    } else {
      result.diagnostics.notes.push_back("no dominant plane found; up from sensor pitch/roll");
    }
  }
  result.addTiming("up", sw.lap());
  report(0.2, "up vector");

  // --- Isolating planar points ------------------------------------------------------------------
  const float cell = pp.leaf > 0.f ? pp.leaf : 0.01f;
  const auto up_facing = facingUp(cloud, up, params.integer("normal_k"), cell, gamma);
  std::vector<int> planar;
  for (std::size_t i = 0; i < n; ++i)
    if (up_facing[i]) planar.push_back(static_cast<int>(i));
  result.addTiming("normals", sw.lap());
  report(0.35, "normals");

  // --- Plane models -----------------------------------------------------------------------------
  std::vector<int> coarse_of;
  const Cloud::Ptr coarse = coarseGrid(cloud, planar, static_cast<float>(params.number("plane_leaf")), coarse_of);
  std::vector<int> all_coarse(coarse->size());
  std::iota(all_coarse.begin(), all_coarse.end(), 0);
  // Neighbouring cells of one up-facing surface are at nearly the same height; a step (the top
  // of a box lying on another) separates surfaces even where they are close.
  const float step = static_cast<float>(params.number("plane_height_tolerance"));
  const auto plane_clusters = cellClustersWhere(
      *coarse, all_coarse, static_cast<float>(params.number("plane_cluster_tolerance")), params.integer("plane_min_size"),
      std::numeric_limits<int>::max(), [&](int a, int b) {
        return std::abs(up.dot(coarse->points[a].getVector3fMap() - coarse->points[b].getVector3fMap())) <= step;
      });
  result.addTiming("plane clusters", sw.lap());
  report(0.45, "plane clusters");

  std::vector<int> cluster_of_coarse(coarse->size(), -1);
  for (std::size_t c = 0; c < plane_clusters.size(); ++c)
    for (int j : plane_clusters[c]) cluster_of_coarse[j] = static_cast<int>(c);
  std::vector<std::vector<int>> fine_members(plane_clusters.size());
  for (int i : planar) {
    const int c = cluster_of_coarse[coarse_of[i]];
    if (c >= 0) fine_members[c].push_back(i);
  }
  HullOptions hull_options;
  hull_options.resolution = static_cast<float>(params.number("hull_resolution"));
  hull_options.alpha = static_cast<float>(params.number("hull_alpha"));
  hull_options.fill_holes = params.flag("hull_fill_holes");
  hull_options.extension = static_cast<float>(params.number("hull_extension"));
  hull_options.margin = static_cast<float>(params.number("hull_margin"));
  const float ring = std::max(hull_options.margin, kRingMin);
  hull_options.max_distance = ring;
  const float h_min = static_cast<float>(params.number("h_min"));
  const float h_max = static_cast<float>(params.number("h_max"));
  std::vector<Eigen::Vector2f> over, under;
  std::vector<Surface> surfaces;
  for (std::size_t c = 0; c < plane_clusters.size(); ++c) {
    RansacOptions o;
    o.distance = eps;
    o.iterations = iterations;
    o.seed = seed + static_cast<std::uint32_t>(c) + 1;
    o.axis = up;
    o.max_angle = gamma;
    const PlaneFit fit = ransacPlane(*coarse, plane_clusters[c], o);
    if (!fit.valid()) continue;
    Surface s;
    s.coefficients = fit.coefficients;
    s.frame = PlaneFrame(fit.coefficients);
    std::vector<Eigen::Vector2f> uv;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : fine_members[c]) {
      const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
      if (std::abs(s.frame.height(p)) > eps) continue;
      s.inliers.push_back(i);
      uv.push_back(s.frame.project(p));
      centroid += p.cast<double>();
    }
    if (s.inliers.size() < 3) continue;
    centroid /= static_cast<double>(s.inliers.size());
    s.height = up.dot(centroid.cast<float>());
    over.clear();
    under.clear();
    if (hull_options.extension > 0.f)
      for (std::size_t v = 0; v < n; ++v) {
        const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
        const float h = s.frame.height(p);
        if (h > h_min && h <= h_max) over.push_back(s.frame.project(p));
        else if (h < -eps) under.push_back(s.frame.project(p));
      }
    s.hull = GridHull(uv, over, under, hull_options);
    surfaces.push_back(std::move(s));
  }
  // Ascending height; ties by first inlier so the order never depends on the sort.
  std::sort(surfaces.begin(), surfaces.end(), [](const Surface& a, const Surface& b) {
    return a.height != b.height ? a.height < b.height : a.inliers.front() < b.inliers.front();
  });
  result.addTiming("plane models", sw.lap());
  report(0.6, "plane models");

  // --- Hierarchical cropping ------------------------------------------------------------------
  auto in_prism = [&](const Surface& s, const Eigen::Vector3f& p) {
    const float h = s.frame.height(p);
    return h > h_min && h <= h_max && s.hull.contains(s.frame.project(p));
  };
  // A small surface standing in a lower surface's prism is an object's top.
  const double top_area = params.number("object_top_max_area");
  for (std::size_t j = 0; j < surfaces.size(); ++j) {
    Surface& s = surfaces[j];
    if (s.hull.coreArea() >= top_area) continue;
    for (std::size_t i = 0; i < j && s.support; ++i) {
      std::size_t inside = 0;
      for (int v : s.inliers) inside += in_prism(surfaces[i], cloud.points[v].getVector3fMap()) ? 1 : 0;
      if (2 * inside >= s.inliers.size()) s.support = false;
    }
  }
  // An elevated surface is an object's top when the object falls away around it. When the
  // ring around it mostly rises instead, it is the floor of a cavity (a bowl's inside): it
  // is dropped, so the cavity stays one object with its walls.
  std::vector<char> drop(surfaces.size(), 0);
  for (std::size_t j = 0; j < surfaces.size(); ++j) {
    const Surface& s = surfaces[j];
    if (s.support) continue;
    // Votes per angular sector around the hull's centre, so an object standing on one side of
    // a top (which also rises there) does not outvote the edges falling away everywhere else.
    Eigen::Vector2f centre = Eigen::Vector2f::Zero();
    for (int v : s.inliers) centre += s.frame.project(cloud.points[v].getVector3fMap());
    centre /= static_cast<float>(s.inliers.size());
    int rising[kRingSectors] = {}, falling[kRingSectors] = {};
    for (std::size_t v = 0; v < n; ++v) {
      const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
      const float h = s.frame.height(p);
      if (h > h_min + kRingBand || h < -eps - kRingBand || (h >= -eps && h <= h_min)) continue;
      const Eigen::Vector2f uv = s.frame.project(p);
      const float d = s.hull.distance(uv);
      if (!(d > 0.f && d <= ring)) continue;
      const float angle = std::atan2(uv.y() - centre.y(), uv.x() - centre.x());
      const int sector = std::clamp(static_cast<int>((angle + M_PI) / (2 * M_PI) * kRingSectors), 0, kRingSectors - 1);
      ++(h > h_min ? rising : falling)[sector];
    }
    int rising_sectors = 0, seen_sectors = 0;
    for (int k = 0; k < kRingSectors; ++k) {
      if (rising[k] + falling[k] == 0) continue;
      ++seen_sectors;
      rising_sectors += rising[k] > falling[k] ? 1 : 0;
    }
    drop[j] = seen_sectors > 0 && rising_sectors >= kCavitySectors * seen_sectors ? 1 : 0;
    if (getenv("SCI_NORING")) drop[j] = 0;
    if (getenv("SCI_DEBUG")) fprintf(stderr, "surface %zu h=%.3f rising sectors %d of %d\n", j, s.height, rising_sectors, seen_sectors);
  }
  {
    std::vector<Surface> kept;
    for (std::size_t j = 0; j < surfaces.size(); ++j)
      if (!drop[j]) kept.push_back(std::move(surfaces[j]));
    surfaces.swap(kept);
  }
  // Each voxel goes to the highest surface that claims it: its prism (object space) or, for
  // supports, its surface band [-epsilon, h_min].
  const std::size_t m = surfaces.size();
  std::vector<std::vector<int>> space(m), surface_band(m);
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
    for (std::size_t k = m; k-- > 0;) {
      const Surface& s = surfaces[k];
      const float h = s.frame.height(p);
      if (h > h_max || h < -eps) continue;
      if (h <= h_min && !s.support) continue;
      if (!s.hull.contains(s.frame.project(p))) continue;
      (h > h_min ? space[k] : surface_band[k]).push_back(static_cast<int>(v));
      break;
    }
  }
  result.addTiming("crop", sw.lap());
  report(0.75, "cropping");

  // --- Objects --------------------------------------------------------------------------------
  std::vector<std::vector<int>> voxel_segments;
  std::vector<bool> is_object;
  for (std::size_t k = 0; k < m; ++k) {
    if (!surfaces[k].support || surface_band[k].empty()) continue;
    voxel_segments.push_back(surface_band[k]);
    is_object.push_back(false);
  }
  const float obj_tol = static_cast<float>(params.number("object_tolerance"));
  const int obj_min = params.integer("object_min_size"), obj_max = params.integer("object_max_size");
  std::vector<std::vector<int>> objects;
  std::vector<int> object_surface;
  for (std::size_t k = 0; k < m; ++k) {
    auto clusters = cellClusters(cloud, space[k], obj_tol, obj_min, obj_max);
    for (auto& c : clusters) {
      objects.push_back(std::move(c));
      object_surface.push_back(static_cast<int>(k));
    }
  }
  // An object top splits what stands on it from the object below only where the two meet at
  // the top's level (a box on a box). A cluster that touches a lower cluster higher up is part
  // of it (the walls of a pot above its inner bottom): merge them.
  const float contact = static_cast<float>(params.number("stack_contact_height"));
  std::vector<int> parent(objects.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  if (!objects.empty()) {
    std::vector<int> object_of(n, -1), members;
    for (std::size_t o = 0; o < objects.size(); ++o)
      for (int v : objects[o]) {
        object_of[v] = static_cast<int>(o);
        members.push_back(v);
      }
    const CellIndex index(cloud, members, obj_tol);
    std::vector<int> touching;  // per lower object: voxels of o touching it above the contact height
    std::vector<int> seen(objects.size(), -1);
    for (std::size_t o = 0; o < objects.size(); ++o) {
      const Surface& top = surfaces[object_surface[o]];
      if (top.support) continue;
      touching.assign(objects.size(), 0);
      for (int v : objects[o]) {
        const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
        if (top.frame.height(p) <= h_min + contact) continue;
        index.forRadius(p, obj_tol, [&](int u) {
          const int other = object_of[u];
          if (other < 0 || seen[other] == v || surfaces[object_surface[other]].height >= top.height) return;
          seen[other] = v;  // count each voxel of o once per neighbour object
          ++touching[other];
        });
      }
      for (std::size_t other = 0; other < objects.size(); ++other) {
        if (touching[other] < kMinContactVoxels) continue;
        if (getenv("SCI_DEBUG")) fprintf(stderr, "merge o=%zu(s%d,%zu) other=%zu(s%d,%zu) contacts %d\n", o, object_surface[o], objects[o].size(), other, object_surface[other], objects[other].size(), touching[other]);
        const int a = find(static_cast<int>(o)), b = find(static_cast<int>(other));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  // One object hidden in the middle by a nearer one shows up as two clusters whose tops are
  // the same plane. When everything between the two tops is hidden from the sensor by something
  // nearer, nothing contradicts them being one object: join them.
  if (params.flag("join_occluded") && objects.size() >= 2) {
    std::vector<int> object_of(n, -1);
    for (std::size_t o = 0; o < objects.size(); ++o)
      for (int v : objects[o]) object_of[v] = static_cast<int>(o);
    std::vector<int> owner(m, -1);
    for (std::size_t k = 0; k < m; ++k) {
      if (surfaces[k].support) continue;
      std::vector<int> votes(objects.size(), 0);
      int best = -1;
      for (int v : surfaces[k].inliers)
        if (object_of[v] >= 0 && (best < 0 || ++votes[object_of[v]] > votes[best])) best = object_of[v];
      owner[k] = best;
    }
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = a + 1; b < m; ++b) {
        if (owner[a] < 0 || owner[b] < 0 || find(owner[a]) == find(owner[b])) continue;
        if (object_surface[owner[a]] != object_surface[owner[b]]) continue;
        const Surface& ta = surfaces[a];
        const Surface& tb = surfaces[b];
        if (std::abs(ta.height - tb.height) > eps || ta.frame.normal().dot(tb.frame.normal()) < std::cos(0.5f * gamma))
          continue;
        if (hiddenBetween(cloud, ta.inliers, tb.inliers, objects[owner[a]], objects[owner[b]])) {
          if (getenv("SCI_DEBUG")) fprintf(stderr, "join tops %zu %zu\n", a, b);
          const int ra = find(owner[a]), rb = find(owner[b]);
          parent[std::max(ra, rb)] = std::min(ra, rb);
        }
      }
  }
  std::vector<int> group_slot(objects.size(), -1);
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const int g = find(static_cast<int>(o));
    if (group_slot[g] < 0) {
      group_slot[g] = static_cast<int>(voxel_segments.size());
      voxel_segments.emplace_back();
      is_object.push_back(true);
    }
    auto& dst = voxel_segments[group_slot[g]];
    dst.insert(dst.end(), objects[o].begin(), objects[o].end());
  }
  result.addTiming("objects", sw.lap());
  report(0.9, "objects");

  // --- Results --------------------------------------------------------------------------------
  auto expanded = pre.expand(voxel_segments);
  for (std::size_t s = 0; s < expanded.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.object = is_object[s];
    seg.kind = is_object[s] ? "object" : "plane";
    result.segments.push_back(std::move(seg));
  }
  result.finalizeLabels(scan.cloud->size());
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
    result.diagnostics.planes.push_back(std::move(d));
    char note[160];
    std::snprintf(note, sizeof note, "plane at %.3f m: %s, %d inliers, hull %.3f m^2", s.height,
                  s.support ? "support" : "object top", static_cast<int>(s.inliers.size()), s.hull.coreArea());
    result.diagnostics.notes.push_back(note);
  }
  result.addTiming("labels", sw.lap());
  return result;
}

std::unique_ptr<Segmenter> makeSciSegmenter() { return std::make_unique<SciSegmenter>(); }

}  // namespace rasor
