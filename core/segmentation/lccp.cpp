#include "core/segmentation/lccp.h"

#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/common/timer.h"
#include "core/geometry/clustering.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/factories.h"

// Debian's PCL is compiled as C++14, where pcl::Supervoxel has Eigen's class operator new and
// delete (malloc / free); in this C++17 unit Eigen drops them (aligned new is standard), so
// the shared_ptr disposer instantiated here, which the dynamic linker prefers over the
// library's copy, freed the supervoxels that makeSupervoxels allocated with malloc through the
// global operator delete (valgrind: thousands of mismatched free/delete per LCCP run, ASan:
// alloc-dealloc-mismatch). This one disposer releases them as the library allocated them.
#if defined(__GLIBCXX__)
template <>
void std::_Sp_counted_ptr<pcl::Supervoxel<rasor::PointT>*, __gnu_cxx::_S_atomic>::_M_dispose() noexcept {
  if (!_M_ptr) return;
  _M_ptr->~Supervoxel();
  Eigen::internal::conditional_aligned_free<true>(_M_ptr);
}
#endif

namespace rasor {

namespace {

/// Shape of one segment: least-squares plane, how well it fits, how wide it is.
struct SegmentShape {
  Eigen::Vector4f plane{0, 0, 0, 0};
  float rms = INFINITY;  ///< RMS point-to-plane distance (m)
  float minor = 0;       ///< in-plane extent along the second principal axis (m)
  float major = 0;       ///< in-plane extent along the first principal axis (m)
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

SegmentShape shapeOf(const Cloud& cloud, const std::vector<int>& idx) {
  SegmentShape s;
  if (idx.size() < 3) return s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += cloud.points[i].getVector3fMap().cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = cloud.points[i].getVector3fMap().cast<double>() - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(idx.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  const Eigen::Vector3d e1 = es.eigenvectors().col(1), e2 = es.eigenvectors().col(2);
  s.rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
  std::vector<float> p1, p2;
  p1.reserve(idx.size());
  p2.reserve(idx.size());
  for (int i : idx) {
    const Eigen::Vector3d d = cloud.points[i].getVector3fMap().cast<double>() - mean;
    p1.push_back(static_cast<float>(d.dot(e1)));
    p2.push_back(static_cast<float>(d.dot(e2)));
  }
  s.minor = robustSpread(p1);
  s.major = robustSpread(p2);
  // Orient the normal towards the sensor at the origin, like ransacPlane does.
  Eigen::Vector4f pl(static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()),
                     static_cast<float>(-n.dot(mean)));
  if (pl[3] < 0) pl = -pl;
  s.plane = pl;
  return s;
}


/// Thresholds of the support / object decision (see lccp.h).
struct SupportRules {
  float max_rms = 0.005f, min_extent = 0.3f, margin = 0.015f;
  int min_object = 50;
  bool merge_fragments = true;
  float fragment_tolerance = 0.02f;
};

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

/// Decides support / object / background for every LCCP segment (rules in lccp.h) and pools the
/// fragments: LCCP cuts every concave surface, so the inside of a bowl or a pot comes back as a
/// mosaic of one-supervoxel segments. Segments below `min_object` voxels are pooled, clustered, and
/// each cluster joins the object it touches most (or becomes an object of its own when it is big
/// enough, else background). Rewrites `sets`; returns the support planes with their voxel counts.
std::vector<std::pair<Eigen::Vector4f, int>> classifySegments(const Cloud& cloud, const SupportRules& r,
                                                              std::vector<std::vector<int>>& sets,
                                                              std::vector<std::string>& kind) {
  std::vector<std::pair<Eigen::Vector4f, int>> planes;
  kind.assign(sets.size(), "object");
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (sets[s].size() < 3) continue;
    const SegmentShape shape = shapeOf(cloud, sets[s]);
    if (shape.rms <= r.max_rms && shape.minor >= r.min_extent) {
      kind[s] = "support";
      planes.emplace_back(shape.plane, static_cast<int>(sets[s].size()));
    }
  }
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (kind[s] != "object") continue;
    for (const auto& pl : planes)
      if (liesOnPlane(cloud, sets[s], pl.first, r.margin)) {
        kind[s] = "support";
        break;
      }
  }

  std::vector<int> pool, object_voxels;
  std::vector<int> owner(cloud.size(), -1);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (kind[s] != "object") continue;
    if (static_cast<int>(sets[s].size()) < r.min_object) {
      kind[s] = "background";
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
      kind.push_back(static_cast<int>(g.size()) >= r.min_object ? "object" : "background");
    }
  }
  for (const auto& [target, g] : joins) sets[target].insert(sets[target].end(), g->begin(), g->end());
  // Drop the emptied fragment slots so segment numbering stays dense.
  std::vector<std::vector<int>> kept;
  std::vector<std::string> kept_kind;
  for (std::size_t s = 0; s < sets.size(); ++s)
    if (!sets[s].empty()) {
      kept.push_back(std::move(sets[s]));
      kept_kind.push_back(kind[s]);
    }
  sets.swap(kept);
  kind.swap(kept_kind);
  return planes;
}

}  // namespace

LccpSegmenter::LccpSegmenter() {
  schema_ = ParameterSchema(preprocessSpecs());
  schema_.append({
      numberSpec("voxel_resolution", "Supervoxel voxel size", "m", ParamType::Double, 0.003, 0.05, 0.001, 0.01,
           "Edge of the adjacency octree the supervoxels are built on; below the preprocessing voxel size "
           "it adds nothing."),
      numberSpec("seed_resolution", "Supervoxel seed spacing", "m", ParamType::Double, 0.01, 0.2, 0.005, 0.035,
           "Distance between supervoxel seeds, i.e. the typical supervoxel diameter."),
      numberSpec("colour_importance", "Colour importance", "", ParamType::Double, 0, 10, 0.1, 0,
           "Weight of colour in the supervoxel distance; 0 keeps LCCP purely geometric."),
      numberSpec("spatial_importance", "Spatial importance", "", ParamType::Double, 0, 10, 0.1, 1,
           "Weight of distance to the seed in the supervoxel distance (compactness)."),
      numberSpec("normal_importance", "Normal importance", "", ParamType::Double, 0, 10, 0.1, 4,
           "Weight of normal difference in the supervoxel distance."),
      numberSpec("refine_iterations", "Supervoxel refinement", "iterations", ParamType::Int, 0, 5, 1, 0,
           "Extra reseed-and-grow rounds that make supervoxels follow surfaces more closely."),
      numberSpec("concavity_tolerance", "Concavity tolerance", "deg", ParamType::Double, 0, 90, 0.5, 10,
           "Concave edges flatter than this angle still connect patches (absorbs sensor noise)."),
      numberSpec("smoothness_check", "Smoothness check", "", ParamType::Bool, 0, 1, 1, 0,
           "Cut connections between patches that form a step rather than a crease."),
      numberSpec("smoothness_threshold", "Smoothness threshold", "", ParamType::Double, 0, 2, 0.05, 0.1,
           "Allowed plane-to-plane step, as a fraction of the voxel size, before the smoothness check cuts."),
      numberSpec("sanity_check", "Sanity criterion", "", ParamType::Bool, 0, 1, 1, 1,
           "Invalidate convex connections whose patches meet only at a singular point."),
      numberSpec("extended_convexity", "Extended convexity", "", ParamType::Bool, 0, 1, 1, 0,
           "A connection is convex only if k common neighbours are convexly connected to both patches."),
      numberSpec("k_factor", "Extended convexity k", "neighbours", ParamType::Int, 1, 4, 1, 1,
           "Common neighbours required by extended convexity (ignored when it is off)."),
      numberSpec("min_segment_size", "Minimum segment size", "supervoxels", ParamType::Int, 0, 1000, 1, 0,
           "Segments of fewer supervoxels are merged into their largest neighbour."),
      numberSpec("support_max_rms", "Support flatness", "m", ParamType::Double, 0.0005, 0.05, 0.0005, 0.005,
           "A segment whose RMS distance to its best plane is at most this (and wide enough) is support."),
      numberSpec("support_min_extent", "Support minimum width", "m", ParamType::Double, 0.05, 5, 0.01, 0.3,
           "Smaller in-plane extent a flat segment needs to count as support (tables, shelves, walls)."),
      numberSpec("support_margin", "Support margin", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.015,
           "Segments lying within this distance of a support plane are fragments of that support."),
      numberSpec("min_object_size", "Minimum object size", "voxels", ParamType::Int, 1, 100000, 1, 100,
           "Smaller segments are fragments: merged into the object they touch, or background noise."),
      numberSpec("merge_fragments", "Merge fragments", "", ParamType::Bool, 0, 1, 1, 1,
           "Join fragments (e.g. the concave inside of a bowl, which LCCP cuts into single supervoxels) to "
           "the object they touch instead of dropping them."),
      numberSpec("fragment_tolerance", "Fragment tolerance", "m", ParamType::Double, 0.005, 0.1, 0.001, 0.04,
           "Fragments closer than this to each other or to an object are connected."),
  });
}

Segmentation LccpSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  Stopwatch sw;
  const Preprocessed pre = preprocess(*scan.cloud, preprocessParams(params));
  result.addTiming("preprocess", sw.lap());
  checkCancel(progress);
  const std::size_t nvox = pre.cloud->size();
  // Fewer voxels than a supervoxel needs to estimate a normal: nothing to segment.
  if (nvox < 4) {
    result.finalizeLabels(scan.cloud->size());
    return result;
  }

  const float voxel_res = static_cast<float>(params.number("voxel_resolution"));
  const float seed_res = static_cast<float>(params.number("seed_resolution"));
  pcl::SupervoxelClustering<PointT> supervoxels(voxel_res, seed_res);
  // The voxel cloud is unorganized; the single-camera depth compression is for raw organized frames.
  supervoxels.setUseSingleCameraTransform(false);
  supervoxels.setInputCloud(pre.cloud);
  supervoxels.setColorImportance(static_cast<float>(params.number("colour_importance")));
  supervoxels.setSpatialImportance(static_cast<float>(params.number("spatial_importance")));
  supervoxels.setNormalImportance(static_cast<float>(params.number("normal_importance")));
  std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> clusters;
  supervoxels.extract(clusters);
  if (params.integer("refine_iterations") > 0 && !clusters.empty())
    supervoxels.refineSupervoxels(params.integer("refine_iterations"), clusters);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  supervoxels.getSupervoxelAdjacency(adjacency);
  result.addTiming("supervoxels", sw.lap());
  checkCancel(progress);
  if (clusters.empty()) {
    result.finalizeLabels(scan.cloud->size());
    return result;
  }

  pcl::LCCPSegmentation<PointT> lccp;
  lccp.setConcavityToleranceThreshold(static_cast<float>(params.number("concavity_tolerance")));
  lccp.setSanityCheck(params.flag("sanity_check"));
  lccp.setSmoothnessCheck(params.flag("smoothness_check"), voxel_res, seed_res,
                          static_cast<float>(params.number("smoothness_threshold")));
  lccp.setKFactor(params.flag("extended_convexity") ? static_cast<std::uint32_t>(params.integer("k_factor")) : 0u);
  lccp.setMinSegmentSize(static_cast<std::uint32_t>(params.integer("min_segment_size")));
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.segment();
  std::map<std::uint32_t, std::uint32_t> sv_to_segment;
  lccp.getSupervoxelToSegmentMap(sv_to_segment);
  result.addTiming("lccp", sw.lap());
  checkCancel(progress);

  // Supervoxel label of every voxel: getLabeledCloud walks our voxel cloud in order, one entry per
  // point, so index i is voxel i. Voxels no supervoxel reached (isolated specks) take the segment of
  // the nearest labelled voxel within two octree cells, else stay unlabelled.
  const auto labelled = supervoxels.getLabeledCloud();
  std::vector<std::uint32_t> voxel_segment(nvox, 0);
  std::vector<int> have, missing;
  for (std::size_t v = 0; v < nvox && v < labelled->size(); ++v) {
    const auto it = sv_to_segment.find(labelled->points[v].label);
    if (labelled->points[v].label != 0 && it != sv_to_segment.end()) {
      voxel_segment[v] = it->second + 1;  // LCCP may use segment id 0
      have.push_back(static_cast<int>(v));
    } else {
      missing.push_back(static_cast<int>(v));
    }
  }
  if (!missing.empty() && !have.empty()) {
    const RadiusGrid grid(*pre.cloud, have, 2.f * std::max(voxel_res, 1e-3f));
    std::vector<std::uint32_t> filled(missing.size(), 0);
    for (std::size_t k = 0; k < missing.size(); ++k) {
      const int v = missing[k];
      const auto& p = pre.cloud->points[v];
      float best = INFINITY;
      grid.forNeighbours(v, [&](int j) {
        const auto& q = pre.cloud->points[j];
        const float d = (p.getVector3fMap() - q.getVector3fMap()).squaredNorm();
        if (voxel_segment[j] != 0 && d < best) {
          best = d;
          filled[k] = voxel_segment[j];
        }
      });
    }
    for (std::size_t k = 0; k < missing.size(); ++k) voxel_segment[missing[k]] = filled[k];
  }

  // Voxel sets per segment, ordered by their first voxel so the numbering is deterministic.
  std::map<std::uint32_t, std::size_t> slot;
  std::vector<std::vector<int>> voxel_sets;
  for (std::size_t v = 0; v < nvox; ++v) {
    if (!voxel_segment[v]) continue;
    auto [it, inserted] = slot.try_emplace(voxel_segment[v], voxel_sets.size());
    if (inserted) voxel_sets.emplace_back();
    voxel_sets[it->second].push_back(static_cast<int>(v));
  }
  result.addTiming("labels", sw.lap());

  SupportRules rules;
  rules.max_rms = static_cast<float>(params.number("support_max_rms"));
  rules.min_extent = static_cast<float>(params.number("support_min_extent"));
  rules.margin = static_cast<float>(params.number("support_margin"));
  rules.min_object = params.integer("min_object_size");
  rules.merge_fragments = params.flag("merge_fragments");
  rules.fragment_tolerance = static_cast<float>(params.number("fragment_tolerance"));
  const std::size_t lccp_segments = voxel_sets.size();
  std::vector<std::string> kind;
  const auto support_planes = classifySegments(*pre.cloud, rules, voxel_sets, kind);
  for (const auto& [plane, count] : support_planes) {
    PlaneDiagnostic d;
    d.coefficients = plane;
    d.inliers = count;
    d.height = -plane[3];  // the normal faces the sensor, so the plane lies at -d along it
    result.diagnostics.planes.push_back(d);
  }

  auto expanded = pre.expand(voxel_sets);
  int objects = 0;
  for (std::size_t s = 0; s < expanded.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.object = kind[s] == "object";
    seg.kind = kind[s];
    objects += seg.object ? 1 : 0;
    result.segments.push_back(std::move(seg));
  }
  result.diagnostics.notes.push_back(std::to_string(clusters.size()) + " supervoxels, " +
                                     std::to_string(lccp_segments) + " LCCP segments, " +
                                     std::to_string(support_planes.size()) + " support planes, " +
                                     std::to_string(objects) + " object candidates");
  result.finalizeLabels(scan.cloud->size());
  result.addTiming("support", sw.lap());
  return result;
}

std::unique_ptr<Segmenter> makeLccpSegmenter() { return std::make_unique<LccpSegmenter>(); }

}  // namespace rasor
