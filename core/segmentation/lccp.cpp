#include "core/segmentation/lccp.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/geometry/clustering.h"
#include "core/geometry/moments.h"
#include "core/geometry/pcl_stages.h"
#include "core/geometry/plane.h"
#include "core/geometry/supervoxels.h"
#include "core/segmentation/factories.h"
#include "core/segmentation/object_limits.h"

namespace rasor {

namespace {

/// RANSAC hypotheses for rule 0: the table holds most voxels, so 50 find it as reliably as 200
/// (same learn labels) in a quarter of the time.
constexpr int kSupportFirstIterations = 50;

/// Shape of one segment: least-squares plane, how well it fits, how wide it is.
struct SegmentShape {
  Eigen::Vector4f plane{0, 0, 0, 0};
  float rms = INFINITY;  ///< RMS point-to-plane distance (m)
  float minor = 0;       ///< in-plane extent along the second principal axis (m); 0 when not measured
};

/// Spread of values between the 2nd and 98th percentile: the extent without stray voxels.
float robustSpread(std::vector<float>& v) {
  if (v.size() < 2) return 0;
  const std::size_t lo = v.size() * 2 / 100, hi = std::max(lo, v.size() - 1 - v.size() * 2 / 100);
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  const float a = v[lo];
  std::nth_element(v.begin(), v.begin() + hi, v.end());
  return v[hi] - a;
}

/// The extent costs two selections over the segment; it is measured only when the fit is within
/// `max_rms`, the only case in which a caller asks for it.
SegmentShape shapeOf(const Cloud& cloud, const std::vector<int>& idx, float max_rms = INFINITY) {
  SegmentShape s;
  if (idx.size() < 3) return s;
  const Moments m = momentsOf(cloud, idx);
  const Eigen::Vector3d& mean = m.mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.cov);
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  const Eigen::Vector3d e1 = es.eigenvectors().col(1);
  s.rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
  if (s.rms <= max_rms) {
    std::vector<float> p1;
    p1.reserve(idx.size());
    for (int i : idx) p1.push_back(static_cast<float>((cloud.points[i].getVector3fMap().cast<double>() - mean).dot(e1)));
    s.minor = robustSpread(p1);
  }
  // Orient the normal towards the sensor at the origin, like ransacPlane does.
  Eigen::Vector4f pl(static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()),
                     static_cast<float>(-n.dot(mean)));
  if (pl[3] < 0) pl = -pl;
  s.plane = pl;
  return s;
}

/// True when nearly all of `idx` lies within `margin` of `plane` and nothing rises above 2 x margin.
bool liesOnPlane(const Cloud& cloud, const std::vector<int>& idx, const Eigen::Vector4f& plane, float margin) {
  std::size_t near = 0;
  std::vector<float> dist;
  dist.reserve(idx.size());
  for (int v : idx) {
    const auto& p = cloud.points[v];
    const float d = std::abs(plane[0] * p.x + plane[1] * p.y + plane[2] * p.z + plane[3]);
    dist.push_back(d);
    near += d <= margin ? 1 : 0;
  }
  if (idx.empty() || near * 10 < idx.size() * 9) return false;
  const std::size_t hi = dist.size() - 1 - dist.size() * 2 / 100;
  std::nth_element(dist.begin(), dist.begin() + hi, dist.end());
  return dist[hi] <= 2.f * margin;
}

/// Rule 0 (lccp.h): the dominant plane's interior, found before any supervoxel grows.
struct PlaneInterior {
  std::vector<int> interior;  ///< voxels of the interior (ascending); empty when there is none
  std::vector<int> rest;      ///< every other voxel (ascending)
  Eigen::Vector4f plane{0, 0, 0, 0};
  /// Per voxel: a plane voxel outside the interior whose band cell touches an interior cell.
  std::vector<std::uint8_t> border;
};

/// RANSAC inlier distance is `support_first_distance`, not `support_margin`: a 1.5 cm slab also
/// holds the tops of flat boxes lying on the table (learn25), whose insides would then be table.
PlaneInterior planeInterior(const Cloud& voxels, const Eigen::Vector3f& origin, const LccpConfig& c) {
  PlaneInterior out;
  RansacOptions o;
  o.distance = c.support_first_distance;
  o.iterations = kSupportFirstIterations;
  o.seed = c.seed;
  const PlaneFit fit = ransacPlane(voxels, {}, o);
  if (!fit.valid()) return out;
  const std::size_t n = voxels.size();
  std::vector<std::uint8_t> on(n, 0);
  for (int v : fit.inliers) on[v] = 1;
  // Every voxel off the plane marks the cells of half the band's edge within two cells of its own
  // (at least one band, at most 1.5); inliers in unmarked cells are the interior.
  const float cell = 0.5f * c.support_first_band;
  std::vector<Eigen::Vector3i> key(n);
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(INT32_MAX), hi = Eigen::Vector3i::Constant(INT32_MIN);
  for (std::size_t v = 0; v < n; ++v) {
    key[v] = ((voxels.points[v].getVector3fMap() - origin) / cell).array().floor().cast<int>().matrix();
    lo = lo.cwiseMin(key[v]);
    hi = hi.cwiseMax(key[v]);
  }
  const Eigen::Vector3i dims = hi - lo + Eigen::Vector3i::Ones();
  if (static_cast<std::uint64_t>(dims.x()) * dims.y() * dims.z() > (std::uint64_t(1) << 26)) return out;  // absurd band
  std::vector<std::uint8_t> near(static_cast<std::size_t>(dims.x()) * dims.y() * dims.z(), 0);
  auto at = [&](const Eigen::Vector3i& k) { return (static_cast<std::size_t>(k.z()) * dims.y() + k.y()) * dims.x() + k.x(); };
  // Calls f(cell state) for the cells within `reach` cells of voxel v's (a cube, inside the
  // grid) until f returns true; returns whether it did.
  auto around = [&](std::size_t v, int reach, auto&& f) {
    const Eigen::Vector3i k = key[v] - lo;
    const Eigen::Vector3i from = (k.array() - reach).cwiseMax(0), to = (k + Eigen::Vector3i::Constant(reach)).cwiseMin(dims - Eigen::Vector3i::Ones());
    for (int z = from.z(); z <= to.z(); ++z)
      for (int y = from.y(); y <= to.y(); ++y)
        for (int x = from.x(); x <= to.x(); ++x)
          if (f(near[at({x, y, z})])) return true;
    return false;
  };
  for (std::size_t v = 0; v < n; ++v)
    if (!on[v]) around(v, 2, [](std::uint8_t& state) { return state = 1, false; });
  // Cell states: 1 near something off the plane, 2 holding interior voxels.
  for (std::size_t v = 0; v < n; ++v) {
    std::uint8_t& state = near[at(key[v] - lo)];
    if (on[v] && state != 1) {
      state = 2;
      out.interior.push_back(static_cast<int>(v));
    } else {
      out.rest.push_back(static_cast<int>(v));
    }
  }
  // Only a plane that rule 1 calls support is taken out; a box top filling the view is not.
  const SegmentShape shape =
      out.interior.size() >= 3 ? shapeOf(voxels, out.interior, c.support_max_rms) : SegmentShape{};
  if (out.interior.size() < 3 || shape.rms > c.support_max_rms || shape.minor < c.support_min_extent) {
    out.interior.clear();
    out.rest.clear();
    return out;
  }
  out.plane = fit.coefficients;
  out.border.assign(n, 0);
  for (int v : out.rest)
    out.border[v] = on[v] && around(v, 1, [](std::uint8_t& state) { return state == 2; });
  return out;
}

/// Rule 1b (lccp.h): segments beyond the object limits give their widest plane's largest
/// connected piece to the supports and fall apart into the connected pieces of the rest, which
/// are appended to `sets` as objects.
void splitSupports(const Cloud& cloud, const LccpConfig& r, std::vector<std::vector<int>>& sets,
                   std::vector<SegmentKind>& kind, std::vector<std::pair<Eigen::Vector4f, int>>& planes) {
  const float link = 1.5f * r.voxel_resolution;
  const std::size_t n = sets.size();
  for (std::size_t s = 0; s < n; ++s) {
    if (kind[s] != SegmentKind::Object || sets[s].size() < 3 || !exceedsObjectLimits(cloud, sets[s], r.limits)) continue;
    RansacOptions o;
    o.distance = r.support_margin;
    o.seed = r.seed + static_cast<std::uint32_t>(s);
    const PlaneFit fit = ransacPlane(cloud, sets[s], o);
    if (!fit.valid()) continue;
    auto pieces = euclideanClusters(cloud, fit.inliers, link, 1, std::numeric_limits<int>::max());
    if (pieces.empty()) continue;
    const auto largest = std::max_element(pieces.begin(), pieces.end(),
                                          [](const auto& a, const auto& b) { return a.size() < b.size(); });
    const SegmentShape shape = shapeOf(cloud, *largest);
    if (shape.minor < r.support_min_extent) continue;
    std::vector<int> support = std::move(*largest), rest;
    std::sort(support.begin(), support.end());
    for (int v : sets[s])
      if (!std::binary_search(support.begin(), support.end(), v)) rest.push_back(v);
    planes.emplace_back(shape.plane, static_cast<int>(support.size()));
    sets[s] = std::move(support);
    kind[s] = SegmentKind::Support;
    for (auto& piece : euclideanClusters(cloud, rest, link, 1, std::numeric_limits<int>::max())) {
      sets.push_back(std::move(piece));
      kind.push_back(SegmentKind::Object);
    }
  }
}

/// Decides support / object / background for every LCCP segment (rules in lccp.h) and pools the
/// fragments: LCCP cuts every concave surface, so the inside of a bowl or a pot comes back as a
/// mosaic of one-supervoxel segments. Segments below `min_object` voxels are pooled, clustered, and
/// each cluster joins the object it touches most (or becomes an object of its own when it is big
/// enough, else background). Rewrites `sets`; returns the support planes with their voxel counts.
std::vector<std::pair<Eigen::Vector4f, int>> classifySegments(const Cloud& cloud, const LccpConfig& r,
                                                              std::vector<std::vector<int>>& sets,
                                                              std::vector<SegmentKind>& kind) {
  std::vector<std::pair<Eigen::Vector4f, int>> planes;
  kind.assign(sets.size(), SegmentKind::Object);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (sets[s].size() < 3) continue;
    const SegmentShape shape = shapeOf(cloud, sets[s], r.support_max_rms);
    if (shape.rms <= r.support_max_rms && shape.minor >= r.support_min_extent) {
      kind[s] = SegmentKind::Support;
      planes.emplace_back(shape.plane, static_cast<int>(sets[s].size()));
    }
  }
  if (r.split_supports) splitSupports(cloud, r, sets, kind, planes);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (kind[s] != SegmentKind::Object) continue;
    for (const auto& pl : planes)
      if (liesOnPlane(cloud, sets[s], pl.first, r.support_margin)) {
        kind[s] = SegmentKind::Support;
        break;
      }
  }

  std::vector<int> pool, object_voxels;
  std::vector<int> owner(cloud.size(), -1);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (kind[s] != SegmentKind::Object) continue;
    if (static_cast<int>(sets[s].size()) < r.min_object_size) {
      kind[s] = SegmentKind::Background;
      if (r.merge_fragments) {
        pool.insert(pool.end(), sets[s].begin(), sets[s].end());
        sets[s].clear();
      }
    } else {
      for (int v : sets[s]) owner[v] = static_cast<int>(s);
      object_voxels.insert(object_voxels.end(), sets[s].begin(), sets[s].end());
    }
  }
  if (pool.empty()) return planes;

  const auto groups = euclideanClusters(cloud, pool, r.fragment_tolerance, 1, std::numeric_limits<int>::max());
  const RadiusGrid objects(cloud, object_voxels, r.fragment_tolerance);
  std::vector<std::pair<int, const std::vector<int>*>> joins;  // applied after all votes
  for (const auto& g : groups) {
    std::map<int, int> votes;
    for (int v : g)
      objects.forNeighbours(v, [&](int j) {
        if (owner[j] >= 0) ++votes[owner[j]];
      });
    if (!votes.empty()) {
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      joins.emplace_back(best->first, &g);
    } else {
      sets.push_back(g);
      kind.push_back(static_cast<int>(g.size()) >= r.min_object_size ? SegmentKind::Object : SegmentKind::Background);
    }
  }
  for (const auto& [target, g] : joins) sets[target].insert(sets[target].end(), g->begin(), g->end());
  // Drop the emptied fragment slots so segment numbering stays dense.
  std::vector<std::vector<int>> kept;
  std::vector<SegmentKind> kept_kind;
  for (std::size_t s = 0; s < sets.size(); ++s)
    if (!sets[s].empty()) {
      kept.push_back(std::move(sets[s]));
      kept_kind.push_back(kind[s]);
    }
  sets.swap(kept);
  kind.swap(kept_kind);
  return planes;
}

ParameterBinding<LccpConfig> lccpBinding() {
  using C = LccpConfig;
  ParameterBinding<C> b;
  b.choice(&C::supervoxels, "supervoxels", "Supervoxels",
           {{"rasor", LccpConfig::Supervoxels::Rasor}, {"pcl", LccpConfig::Supervoxels::Pcl}}, "rasor",
           "rasor: RASOR's supervoxels and convexity merging on the preprocessing voxel grid "
           "(core/geometry/supervoxels.h); pcl: PCL's SupervoxelClustering and LCCPSegmentation on their "
           "own octree (slower; kept for comparison).")
      .number(&C::voxel_resolution, "voxel_resolution", "Supervoxel voxel size", "m", 0.003, 0.05, 0.001, 0.01,
              "Edge of the voxels the supervoxels grow on. rasor: at or below the preprocessing voxel size the "
              "preprocessing voxels themselves (finer adds nothing), above it cells of this edge; pcl: the edge "
              "of PCL's adjacency octree over the preprocessing voxels.")
      .number(&C::seed_resolution, "seed_resolution", "Supervoxel seed spacing", "m", 0.01, 0.2, 0.005, 0.04,
              "Distance between supervoxel seeds, i.e. the typical supervoxel diameter. PCL's supervoxels "
              "(supervoxels = pcl) come out about 40 % fewer for the same spacing: 3.5 cm there is close to "
              "4 cm here.")
      .number(&C::colour_importance, "colour_importance", "Colour importance", "", 0, 10, 0.1, 0,
              "Weight of colour in the supervoxel distance; 0 keeps LCCP purely geometric.")
      .number(&C::spatial_importance, "spatial_importance", "Spatial importance", "", 0, 10, 0.1, 1,
              "Weight of distance to the seed in the supervoxel distance (compactness).")
      .number(&C::normal_importance, "normal_importance", "Normal importance", "", 0, 10, 0.1, 4,
              "Weight of normal difference in the supervoxel distance.")
      .number(&C::refine_iterations, "refine_iterations", "Supervoxel refinement", "iterations", 0, 5, 1, 0,
              "Extra reseed-and-grow rounds that make supervoxels follow surfaces more closely.")
      .number(&C::concavity_tolerance, "concavity_tolerance", "Concavity tolerance", "deg", 0, 90, 0.5, 10,
              "Concave edges flatter than this angle still connect patches (absorbs sensor noise).")
      .flag(&C::smoothness_check, "smoothness_check", "Smoothness check", false,
            "Cut connections between patches that form a step rather than a crease.")
      .number(&C::smoothness_threshold, "smoothness_threshold", "Smoothness threshold", "", 0, 2, 0.05, 0.1,
              "Allowed plane-to-plane step, as a fraction of the voxel size, before the smoothness check cuts.")
      .flag(&C::sanity_check, "sanity_check", "Sanity criterion", true,
            "Invalidate convex connections whose patches meet only at a singular point.")
      .flag(&C::extended_convexity, "extended_convexity", "Extended convexity", false,
            "A connection is convex only if k common neighbours are convexly connected to both patches.")
      .number(&C::k_factor, "k_factor", "Extended convexity k", "neighbours", 1, 4, 1, 1,
              "Common neighbours required by extended convexity (ignored when it is off).")
      .number(&C::min_segment_size, "min_segment_size", "Minimum segment size", "supervoxels", 0, 1000, 1, 0,
              "Segments of fewer supervoxels are merged into their largest neighbour.")
      .number(&C::support_max_rms, "support_max_rms", "Support flatness", "m", 0.0005, 0.05, 0.0005, 0.005,
              "A segment whose RMS distance to its best plane is at most this (and wide enough) is support.")
      .number(&C::support_min_extent, "support_min_extent", "Support minimum width", "m", 0.05, 5, 0.01, 0.3,
              "Smaller in-plane extent a flat segment needs to count as support (tables, shelves, walls).")
      .number(&C::support_margin, "support_margin", "Support margin", "m", 0.002, 0.1, 0.001, 0.015,
              "Segments lying within this distance of a support plane are fragments of that support.")
      .number(&C::min_object_size, "min_object_size", "Minimum object size", "voxels", 1, 100000, 1, 100,
              "Smaller segments are fragments: merged into the object they touch, or background noise.")
      .flag(&C::merge_fragments, "merge_fragments", "Merge fragments", true,
            "Join fragments (e.g. the concave inside of a bowl, which LCCP cuts into single supervoxels) to "
           "the object they touch instead of dropping them.")
      .number(&C::fragment_tolerance, "fragment_tolerance", "Fragment tolerance", "m", 0.005, 0.1, 0.001, 0.04,
              "Fragments closer than this to each other or to an object are connected.")
      .flag(&C::split_supports, "split_supports", "Split supports off", true,
            "A segment larger or longer than any object keeps its widest plane as support and falls apart into the "
            "connected pieces of the rest (a table that LCCP joined to an object standing on it).")
      .flag(&C::support_first, "support_first", "Support first", true,
            "Find the dominant plane before the supervoxels: when rule 1 would call its interior support, the "
            "interior grows no supervoxels and is joined to the segments that meet it flat. On mOSD's tabletops "
            "that is 65-88 % of the voxels (lccp about twice as fast, equal quality).")
      .number(&C::support_first_distance, "support_first_distance", "Support-first plane distance", "m", 0.002,
              0.05, 0.001, 0.008,
              "Voxels within this distance of the dominant plane belong to it; a flat box lying on the table "
              "rises above it.")
      .number(&C::support_first_band, "support_first_band", "Support-first band", "m", 0.01, 0.2, 0.005, 0.04,
              "Plane voxels closer than this to anything off the plane still grow supervoxels, so objects "
              "meet the table as they would without the shortcut.")
      .number(&C::seed, "seed", "Random seed", "", 0, 1000000, 1, 1,
              "Seed of the RANSAC planes (rule 0's dominant plane, rule 1b's split).");
  bindObjectLimits(b, &C::limits);
  bindPanelRule(b, &C::panels);
  return b;
}

/// RASOR's supervoxels + convexity merging (core/geometry/supervoxels.h) on the preprocessing
/// voxels, or on cells of voxel_resolution when that is coarser (or there is no voxel grid).
/// With `support_first`, the interior of the dominant plane (rule 0) grows no supervoxels and
/// joins the LCCP segments that meet it flat into one segment. False when there are no supervoxels.
bool rasorSupervoxelLccp(VoxelFrame& frame, const LccpConfig& c, std::vector<std::uint32_t>& voxel_segment,
                         std::size_t& supervoxels) {
  const Cloud& cloud = *frame.pre.cloud;
  const float leaf = frame.preprocess.leaf;
  // The preprocessing voxels serve as they are unless the supervoxel voxels are to be coarser
  // (the 0.1 % absorbs a value typed as the same number of centimetres).
  const bool own_grid = leaf > 0.f && c.voxel_resolution <= leaf * 1.001f;
  Preprocessed coarse;
  if (!own_grid) {
    PreprocessParams p;
    p.crop = false;
    p.leaf = c.voxel_resolution;
    coarse = preprocessUncached(cloud, p);
  }
  const Cloud& cells = own_grid ? cloud : *coarse.cloud;
  const Eigen::Vector3f origin = own_grid ? frame.pre.grid_origin : coarse.grid_origin;
  PlaneInterior plane;
  Cloud rest;  // the voxels that still grow supervoxels, when rule 0 took the interior out
  if (c.support_first) {
    plane = planeInterior(cells, origin, c);
    rest.resize(plane.rest.size());
    for (std::size_t k = 0; k < plane.rest.size(); ++k) rest.points[k] = cells.points[plane.rest[k]];
    if (!plane.interior.empty())
      frame.diagnostics.notes.push_back("support first: " + std::to_string(plane.interior.size()) + " of " +
                                        std::to_string(cells.size()) + " voxels are the dominant plane's interior");
    frame.stage("support first", 0.2);
  }
  const bool reduced = !plane.interior.empty();
  const Cloud& voxels = reduced ? rest : cells;

  SupervoxelSettings s;
  s.voxel_edge = own_grid ? leaf : c.voxel_resolution;
  s.grid_origin = origin;
  s.seed_resolution = c.seed_resolution;
  s.colour_importance = c.colour_importance;
  s.spatial_importance = c.spatial_importance;
  s.normal_importance = c.normal_importance;
  s.refine_iterations = c.refine_iterations;
  const SupervoxelGraph graph = computeSupervoxels(voxels, s);
  supervoxels = graph.supervoxels.size();
  frame.stage("supervoxels", 0.4);
  if (graph.supervoxels.empty() && !reduced) return false;

  ConvexitySettings m;
  m.concavity_tolerance = c.concavity_tolerance;
  m.sanity_check = c.sanity_check;
  m.smoothness_check = c.smoothness_check;
  m.smoothness_threshold = c.smoothness_threshold;
  m.voxel_edge = s.voxel_edge;
  m.seed_resolution = c.seed_resolution;
  m.k_factor = c.extended_convexity ? c.k_factor : 0;
  m.min_segment_size = c.min_segment_size;
  const std::vector<std::uint32_t> segment = convexSegments(graph, m);
  frame.stage("lccp", 0.7);

  // Segment + 1 per cell; the interior takes the label after the last LCCP segment's.
  std::vector<std::uint32_t> cell_segment(cells.size(), 0);
  for (std::size_t k = 0; k < voxels.size(); ++k) {
    const std::int32_t sv = graph.voxel_supervoxel[k];
    if (sv >= 0) cell_segment[reduced ? plane.rest[k] : k] = segment[sv] + 1;
  }
  if (reduced) {
    // Without the shortcut, LCCP joins the plane's interior to every segment that meets it across
    // a flat connection: those whose supervoxels at the interior's border lie on the plane.
    const std::uint32_t interior_label =
        (segment.empty() ? 0u : *std::max_element(segment.begin(), segment.end()) + 1u) + 1u;
    std::vector<std::uint8_t> at_border(graph.supervoxels.size(), 0);
    for (std::size_t k = 0; k < voxels.size(); ++k)
      if (plane.border[plane.rest[k]] && graph.voxel_supervoxel[k] >= 0) at_border[graph.voxel_supervoxel[k]] = 1;
    const float cos_flat = std::cos(c.concavity_tolerance * 0.017453293f);
    std::vector<std::uint8_t> joins(segment.empty() ? 0 : interior_label, 0);
    for (std::size_t t = 0; t < graph.supervoxels.size(); ++t) {
      const Supervoxel& sv = graph.supervoxels[t];
      if (at_border[t] && std::abs(plane.plane.head<3>().dot(sv.centroid) + plane.plane[3]) <= c.support_first_distance &&
          std::abs(plane.plane.head<3>().dot(sv.normal)) >= cos_flat)
        joins[segment[t] + 1] = 1;
    }
    for (auto& label : cell_segment)
      if (label < joins.size() && joins[label]) label = interior_label;
    for (int v : plane.interior) cell_segment[v] = interior_label;
  }
  voxel_segment.assign(cloud.size(), 0);
  for (std::size_t v = 0; v < cloud.size(); ++v) {
    const int cell = own_grid ? static_cast<int>(v) : coarse.point_to_voxel[v];
    if (cell >= 0) voxel_segment[v] = cell_segment[cell];
  }
  return true;
}

/// PCL's SupervoxelClustering + LCCPSegmentation (the plugin, core/geometry/pcl_stages.h).
/// Voxels no supervoxel reached (isolated specks) take the segment of the nearest labelled voxel
/// within two octree cells, else stay unlabelled. False when there are no supervoxels.
bool pclSupervoxelLccp(VoxelFrame& frame, const LccpConfig& c, std::vector<std::uint32_t>& voxel_segment,
                       std::size_t& supervoxels) {
  const Cloud::Ptr& cloud = frame.pre.cloud;
  const std::size_t nvox = cloud->size();
  SupervoxelLccpSettings settings;
  settings.voxel_resolution = c.voxel_resolution;
  settings.seed_resolution = c.seed_resolution;
  settings.colour_importance = c.colour_importance;
  settings.spatial_importance = c.spatial_importance;
  settings.normal_importance = c.normal_importance;
  settings.refine_iterations = c.refine_iterations;
  settings.concavity_tolerance = c.concavity_tolerance;
  settings.sanity_check = c.sanity_check;
  settings.smoothness_check = c.smoothness_check;
  settings.smoothness_threshold = c.smoothness_threshold;
  settings.k_factor = c.extended_convexity ? static_cast<std::uint32_t>(c.k_factor) : 0u;
  settings.min_segment_size = static_cast<std::uint32_t>(c.min_segment_size);
  const SupervoxelLccpResult sv =
      supervoxelLccp(cloud, settings, [&frame](const char* name, double fraction) { frame.stage(name, fraction); });
  supervoxels = sv.supervoxels;
  if (sv.supervoxels == 0) return false;

  voxel_segment = sv.segment;
  voxel_segment.resize(nvox, 0);
  std::vector<int> have, missing;
  for (std::size_t v = 0; v < nvox && v < sv.labelled; ++v) {
    if (voxel_segment[v] != 0) have.push_back(static_cast<int>(v));
    else missing.push_back(static_cast<int>(v));
  }
  if (!missing.empty() && !have.empty()) {
    const RadiusGrid grid(*cloud, have, 2.f * std::max(c.voxel_resolution, 1e-3f));
    std::vector<std::uint32_t> filled(missing.size(), 0);
    for (std::size_t k = 0; k < missing.size(); ++k) {
      const int v = missing[k];
      const auto& p = cloud->points[v];
      float best = INFINITY;
      grid.forNeighbours(v, [&](int j) {
        const auto& q = cloud->points[j];
        const float d = (p.getVector3fMap() - q.getVector3fMap()).squaredNorm();
        if (voxel_segment[j] != 0 && d < best) {
          best = d;
          filled[k] = voxel_segment[j];
        }
      });
    }
    for (std::size_t k = 0; k < missing.size(); ++k) voxel_segment[missing[k]] = filled[k];
  }
  return true;
}

}  // namespace

LccpSegmenter::LccpSegmenter() : AlgorithmSegmenter(lccpBinding()) {}

VoxelSegments LccpSegmenter::segmentVoxels(VoxelFrame& frame, const LccpConfig& c) const {
  const Cloud::Ptr& cloud = frame.pre.cloud;
  const std::size_t nvox = cloud->size();
  // Fewer voxels than a supervoxel needs to estimate a normal: nothing to segment.
  if (nvox < 4) return {};

  // Per voxel: LCCP segment + 1, 0 where no supervoxel reached.
  std::vector<std::uint32_t> voxel_segment;
  std::size_t supervoxels = 0;
  if (c.supervoxels == LccpConfig::Supervoxels::Pcl) {
    if (!pclSupervoxelLccp(frame, c, voxel_segment, supervoxels)) return {};
  } else {
    if (!rasorSupervoxelLccp(frame, c, voxel_segment, supervoxels)) return {};
  }

  // Voxel sets per segment, ordered by their first voxel so the numbering is deterministic.
  const std::uint32_t top = voxel_segment.empty() ? 0 : *std::max_element(voxel_segment.begin(), voxel_segment.end());
  std::vector<std::int32_t> slot(std::size_t(top) + 1, -1);
  std::vector<std::vector<int>> voxel_sets;
  for (std::size_t v = 0; v < nvox; ++v) {
    const std::uint32_t seg = voxel_segment[v];
    if (!seg) continue;
    if (slot[seg] < 0) {
      slot[seg] = static_cast<std::int32_t>(voxel_sets.size());
      voxel_sets.emplace_back();
    }
    voxel_sets[slot[seg]].push_back(static_cast<int>(v));
  }
  frame.stage("voxel labels", 0.8);

  const std::size_t lccp_segments = voxel_sets.size();
  std::vector<SegmentKind> kind;
  const auto support_planes = classifySegments(*cloud, c, voxel_sets, kind);
  for (const auto& [plane, count] : support_planes) {
    PlaneDiagnostic d;
    d.coefficients = plane;
    d.inliers = count;
    d.height = -plane[3];  // the normal faces the sensor, so the plane lies at -d along it
    frame.diagnostics.planes.push_back(d);
  }

  VoxelSegments out;
  for (std::size_t s = 0; s < voxel_sets.size(); ++s) out.push_back({std::move(voxel_sets[s]), kind[s]});
  applyObjectLimits(*cloud, c.limits, out);
  applyPanelRule(*cloud, c.panels, out, frame.diagnostics, frame.preprocess.leaf);
  int objects = 0;
  for (const auto& s : out) objects += s.kind == SegmentKind::Object ? 1 : 0;
  frame.diagnostics.notes.push_back(std::to_string(supervoxels) + " supervoxels, " +
                                    std::to_string(lccp_segments) + " LCCP segments, " +
                                    std::to_string(support_planes.size()) + " support planes, " +
                                    std::to_string(objects) + " object candidates");
  frame.stage("support", 0.9);
  return out;
}

std::unique_ptr<Segmenter> makeLccpSegmenter() { return std::make_unique<LccpSegmenter>(); }

}  // namespace rasor
