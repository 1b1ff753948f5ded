// The PCL reference pipelines of `bench` (baselines.h), built as a plugin
// (librasor_pcl_baselines.so): they need PCL's surface module, which links VTK, so rasor-cli
// loads them only when it runs a baseline.
#include "core/experiments/baselines.h"
#include "core/experiments/baseline_plugin.h"
#include "core/geometry/pcl_stages.h"

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/region_growing_rgb.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <climits>
#include <map>
#include <cmath>

#include "core/common/error.h"
#include "core/common/timer.h"

namespace rasor {

namespace {

/// NaN removal, crop box and voxel grid, all PCL; keeps what is needed to label input points.
struct Front {
  Cloud::Ptr voxels{new Cloud};
  pcl::IndicesPtr kept{new pcl::Indices};  ///< input indices that survived NaN removal and the crop
  pcl::VoxelGrid<PointT> grid;
  bool gridded = false;
};

void runFront(const Scan& scan, const BaselineParams& p, Front& f, Segmentation& out, Stopwatch& sw) {
  const Cloud::ConstPtr cloud = scan.cloud;
  pcl::IndicesPtr finite(new pcl::Indices);
  pcl::removeNaNFromPointCloud(*cloud, *finite);
  out.addTiming("nan", sw.lap());
  if (p.pre.crop) {
    pcl::CropBox<PointT> box;
    box.setInputCloud(cloud);
    box.setIndices(finite);
    box.setMin(Eigen::Vector4f(p.pre.box_min.x(), p.pre.box_min.y(), p.pre.box_min.z(), 1.f));
    box.setMax(Eigen::Vector4f(p.pre.box_max.x(), p.pre.box_max.y(), p.pre.box_max.z(), 1.f));
    box.filter(*f.kept);
  } else {
    f.kept = finite;
  }
  out.addTiming("crop", sw.lap());
  if (f.kept->empty()) return;
  if (p.pre.leaf > 0) {
    f.grid.setInputCloud(cloud);
    f.grid.setIndices(f.kept);
    f.grid.setLeafSize(p.pre.leaf, p.pre.leaf, p.pre.leaf);
    f.grid.setSaveLeafLayout(true);  // needed to carry voxel labels back to the input points
    f.grid.filter(*f.voxels);
    f.gridded = true;
  } else {
    pcl::copyPointCloud(*cloud, *f.kept, *f.voxels);
  }
  out.addTiming(p.pre.leaf > 0 ? "voxel" : "copy", sw.lap());
}

/// Voxel index of every input point (-1 when dropped), from the grid's saved leaf layout. Scalar
/// floors plus getCentroidIndexAt: Eigen's array floor was 6x slower, and copying the layout
/// (getLeafLayout returns by value) costs a megabyte-sized allocation per scan.
std::vector<int> inputToVoxel(const Scan& scan, const Front& f) {
  std::vector<int> map(scan.size(), -1);
  if (!f.gridded) {
    for (std::size_t k = 0; k < f.kept->size(); ++k) map[static_cast<std::size_t>((*f.kept)[k])] = static_cast<int>(k);
    return map;
  }
  const Eigen::Vector3f inv = f.grid.getLeafSize().cwiseInverse();
  // Neighbouring pixels of a row mostly share a voxel: remember the last cell and skip the
  // (cache-missing) layout lookup when it repeats.
  Eigen::Vector3i last(INT_MIN, INT_MIN, INT_MIN);
  int last_index = -1;
  for (const auto i : *f.kept) {
    const auto& p = scan.cloud->points[static_cast<std::size_t>(i)];
    const Eigen::Vector3i ijk(static_cast<int>(std::floor(p.x * inv.x())), static_cast<int>(std::floor(p.y * inv.y())),
                              static_cast<int>(std::floor(p.z * inv.z())));
    if (ijk != last) {
      last = ijk;
      last_index = f.grid.getCentroidIndexAt(ijk);
    }
    map[static_cast<std::size_t>(i)] = last_index;
  }
  return map;
}

/// Voxel segments -> input-point segments and labels.
void finish(const Scan& scan, const Front& f, const std::vector<pcl::Indices>& voxel_sets,
            const std::vector<SegmentKind>& kinds, Segmentation& out) {
  std::vector<int> owner(f.voxels->size(), -1);
  for (std::size_t s = 0; s < voxel_sets.size(); ++s)
    for (const auto v : voxel_sets[s]) owner[static_cast<std::size_t>(v)] = static_cast<int>(s);
  out.segments.resize(voxel_sets.size());
  for (std::size_t s = 0; s < voxel_sets.size(); ++s) {
    out.segments[s].kind = kinds[s];
  }
  const auto map = inputToVoxel(scan, f);
  for (std::size_t i = 0; i < map.size(); ++i)
    if (map[i] >= 0 && owner[static_cast<std::size_t>(map[i])] >= 0)
      out.segments[static_cast<std::size_t>(owner[static_cast<std::size_t>(map[i])])].indices.push_back(static_cast<int>(i));
  out.finalizeLabels(scan.size());
}

/// The start of every baseline: the output sized like the scan, then runFront. False when fewer
/// than three points survive; `out` is then final (every point unlabelled).
bool begin(const Scan& scan, const BaselineParams& p, Front& f, Segmentation& out, Stopwatch& sw) {
  out.width = scan.cloud->width;
  out.height = scan.cloud->height;
  runFront(scan, p, f, out, sw);
  if (f.voxels->size() >= 3) return true;
  out.finalizeLabels(scan.size());
  return false;
}

/// One RANSAC plane with PCL (deterministic: PCL seeds its sampler with a constant).
void dominantPlane(const Cloud::ConstPtr& voxels, const BaselineParams& p, pcl::PointIndices& inliers,
                   pcl::ModelCoefficients& coefficients) {
  pcl::SACSegmentation<PointT> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(p.plane_distance);
  sac.setMaxIterations(p.plane_iterations);
  sac.setInputCloud(voxels);
  sac.segment(inliers, coefficients);
}

/// The dominant plane's inliers as the support segment (first in `sets`), with its diagnostics.
void addSupport(const pcl::PointIndices& inliers, const pcl::ModelCoefficients& coefficients,
                std::vector<pcl::Indices>& sets, std::vector<SegmentKind>& kinds, Segmentation& out) {
  if (inliers.indices.empty()) return;
  sets.push_back(inliers.indices);
  kinds.push_back(SegmentKind::Support);
  PlaneDiagnostic d;
  if (coefficients.values.size() == 4)
    d.coefficients = Eigen::Vector4f(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                                     coefficients.values[3]);
  d.inliers = static_cast<int>(inliers.indices.size());
  out.diagnostics.planes.push_back(d);
}

/// Indices of the points of `cloud` that are not in `inliers`, in order.
pcl::IndicesPtr offPlane(const Cloud& cloud, const pcl::PointIndices& inliers) {
  std::vector<char> on_plane(cloud.size(), 0);
  for (const auto i : inliers.indices) on_plane[static_cast<std::size_t>(i)] = 1;
  pcl::IndicesPtr rest(new pcl::Indices);
  for (std::size_t i = 0; i < on_plane.size(); ++i)
    if (!on_plane[i]) rest->push_back(static_cast<pcl::index_t>(i));
  return rest;
}

Segmentation runPclEuclidean(const Scan& scan, const BaselineParams& p) {
  Segmentation out;
  Stopwatch sw;
  Front f;
  if (!begin(scan, p, f, out, sw)) return out;

  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients::Ptr coefficients(new pcl::ModelCoefficients);
  dominantPlane(f.voxels, p, *inliers, *coefficients);
  out.addTiming("plane", sw.lap());

  const pcl::IndicesPtr rest = offPlane(*f.voxels, *inliers);
  pcl::IndicesPtr candidates = rest;
  if (inliers->indices.size() >= 3) {
    Cloud::Ptr projected(new Cloud), hull(new Cloud);
    pcl::ProjectInliers<PointT> project;
    project.setModelType(pcl::SACMODEL_PLANE);
    project.setInputCloud(f.voxels);
    project.setIndices(inliers);
    project.setModelCoefficients(coefficients);
    project.filter(*projected);
    pcl::ConvexHull<PointT> chull;
    chull.setInputCloud(projected);
    chull.setDimension(2);
    chull.reconstruct(*hull);
    out.addTiming("hull", sw.lap());
    if (hull->size() >= 3) {
      pcl::PointIndices above;
      pcl::ExtractPolygonalPrismData<PointT> prism;
      prism.setInputCloud(f.voxels);
      prism.setIndices(rest);
      prism.setInputPlanarHull(hull);
      prism.setHeightLimits(p.prism_min_height, p.prism_max_height);
      prism.segment(above);
      candidates.reset(new pcl::Indices(above.indices));
    }
    out.addTiming("prism", sw.lap());
  }

  std::vector<pcl::PointIndices> clusters;
  if (!candidates->empty()) {
    pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
    pcl::EuclideanClusterExtraction<PointT> ec;
    ec.setClusterTolerance(p.cluster_tolerance);
    ec.setMinClusterSize(p.min_cluster_size);
    ec.setMaxClusterSize(p.max_cluster_size);
    ec.setSearchMethod(tree);
    ec.setInputCloud(f.voxels);
    ec.setIndices(candidates);
    ec.extract(clusters);
  }
  out.addTiming("clustering", sw.lap());

  std::vector<pcl::Indices> sets;
  std::vector<SegmentKind> kinds;
  addSupport(*inliers, *coefficients, sets, kinds, out);
  for (auto& c : clusters) {
    sets.push_back(std::move(c.indices));
    kinds.push_back(SegmentKind::Object);
  }
  finish(scan, f, sets, kinds, out);
  out.addTiming("labels", sw.lap());
  return out;
}

Segmentation runPclRegionGrowingRgb(const Scan& scan, const BaselineParams& p) {
  Segmentation out;
  Stopwatch sw;
  Front f;
  if (!begin(scan, p, f, out, sw)) return out;

  // Support first: the dominant plane's inliers are the table, region growing runs on the rest
  // (growing over the table would leak into every object of a similar colour).
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  dominantPlane(f.voxels, p, inliers, coefficients);
  const pcl::IndicesPtr rest = offPlane(*f.voxels, inliers);
  std::vector<pcl::Indices> sets;
  std::vector<SegmentKind> kinds;
  addSupport(inliers, coefficients, sets, kinds, out);
  out.addTiming("plane", sw.lap());

  std::vector<pcl::PointIndices> regions;
  if (!rest->empty()) {
    pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
    pcl::RegionGrowingRGB<PointT> rg;
    rg.setInputCloud(f.voxels);
    rg.setIndices(rest);
    rg.setSearchMethod(tree);
    rg.setDistanceThreshold(p.rg_distance);
    rg.setPointColorThreshold(p.rg_point_colour);
    rg.setRegionColorThreshold(p.rg_region_colour);
    rg.setMinClusterSize(p.rg_min_cluster_size);
    rg.setNumberOfRegionNeighbours(static_cast<unsigned>(p.rg_neighbours));
    rg.extract(regions);
  }
  for (auto& r : regions) {
    sets.push_back(std::move(r.indices));
    kinds.push_back(SegmentKind::Object);
  }
  out.addTiming("region growing", sw.lap());
  finish(scan, f, sets, kinds, out);
  out.addTiming("labels", sw.lap());
  return out;
}

/// PCL's supervoxels + LCCP as its example program runs them (example_lccp_segmentation.cpp
/// defaults, in BaselineParams), on every cropped point, after the dominant plane's inliers are
/// removed as support.
Segmentation runPclLccp(const Scan& scan, const BaselineParams& p) {
  Segmentation out;
  Stopwatch sw;
  BaselineParams front = p;
  front.pre.leaf = 0;  // SupervoxelClustering builds its own octree voxels
  Front f;
  if (!begin(scan, front, f, out, sw)) return out;
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  dominantPlane(f.voxels, p, inliers, coefficients);
  const pcl::IndicesPtr rest = offPlane(*f.voxels, inliers);  // f.voxels index of each supervoxel input point
  Cloud::Ptr objects(new Cloud);
  pcl::copyPointCloud(*f.voxels, *rest, *objects);
  std::vector<pcl::Indices> sets;
  std::vector<SegmentKind> kinds;
  addSupport(inliers, coefficients, sets, kinds, out);
  out.addTiming("plane", sw.lap());

  if (objects->size() >= 4) {
    // The same PCL classes RASOR's lccp calls (core/geometry/pcl_stages.h), with the example's values.
    SupervoxelLccpSettings settings;
    settings.voxel_resolution = p.sv_voxel_resolution;
    settings.seed_resolution = p.sv_seed_resolution;
    settings.colour_importance = p.sv_colour_importance;
    settings.spatial_importance = p.sv_spatial_importance;
    settings.normal_importance = p.sv_normal_importance;
    settings.concavity_tolerance = p.lccp_concavity_tolerance;
    settings.sanity_check = false;
    settings.smoothness_check = true;
    settings.smoothness_threshold = p.lccp_smoothness_threshold;
    const SupervoxelLccpResult sv =
        supervoxelLccp(objects, settings, [&](const char* stage, double) { out.addTiming(stage, sw.lap()); });
    std::map<std::uint32_t, std::size_t> slot;
    for (std::size_t k = 0; k < rest->size() && k < sv.labelled; ++k) {
      if (sv.segment[k] == 0) continue;
      const auto [it, fresh] = slot.try_emplace(sv.segment[k], sets.size());
      if (fresh) {
        sets.emplace_back();
        kinds.push_back(SegmentKind::Object);
      }
      sets[it->second].push_back((*rest)[k]);
    }
  }
  finish(scan, f, sets, kinds, out);
  out.addTiming("labels", sw.lap());
  return out;
}

Segmentation runNamed(const std::string& name, const Scan& scan, const BaselineParams& params) {
  if (name == "pcl-euclidean") return runPclEuclidean(scan, params);
  if (name == "pcl-rgrgb") return runPclRegionGrowingRgb(scan, params);
  if (name == "pcl-rgrgb-full") {
    BaselineParams full = params;
    full.pre.leaf = 0;
    full.rg_min_cluster_size = params.rg_min_cluster_size * params.full_size_factor;
    return runPclRegionGrowingRgb(scan, full);
  }
  if (name == "pcl-lccp") return runPclLccp(scan, params);
  throw AlgorithmError("", name, "unknown baseline; known: pcl-euclidean, pcl-rgrgb, pcl-rgrgb-full, pcl-lccp");
}

}  // namespace
}  // namespace rasor

extern "C" __attribute__((visibility("default"))) bool rasor_pcl_baselines_run_v1(rasor::BaselineCall* call) {
  if (!call) return false;
  if (call->abi != rasor::kBaselinePluginAbi || call->version != RASOR_VERSION) {
    call->error_field = "plugin";
    call->error_message = "baseline plugin of RASOR " RASOR_VERSION " called by RASOR " + call->version + ": install matching versions";
    return false;
  }
  // PCL reports on its console; RASOR reports through its errors, one line each.
  static const bool quiet = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
  (void)quiet;
  try {
    call->result = rasor::runNamed(*call->name, *call->scan, *call->params);
    return true;
  } catch (const rasor::Error& e) {
    call->error_source = e.source();
    call->error_field = e.field();
    call->error_message = e.problem();
  } catch (const std::exception& e) {
    call->error_field = *call->name;
    call->error_message = e.what();
  }
  return false;
}
