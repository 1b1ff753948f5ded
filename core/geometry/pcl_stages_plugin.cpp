// The PCL stage plugin (librasor_pcl_stages.so): PCL's supervoxels + LCCP and VFH behind the C
// entry points of pcl_stages_abi.h. Only PCL and the standard library in here: the plugin must
// load into any RASOR program, whether or not it exports RASOR's own symbols.
#include <pcl/console/print.h>
#include <pcl/features/vfh.h>
#include <pcl/search/brute_force.h>
#include <pcl/segmentation/lccp_segmentation.h>

#include <cmath>
#include <exception>
#include <map>

#include "core/geometry/pcl_stages_abi.h"

using rasor::PointT;

namespace {

/// Runs `body` for a call of this interface version; exceptions come back as the call's error.
template <typename Call, typename Body>
bool guarded(Call* call, Body&& body) {
  if (!call) return false;
  if (call->abi != rasor::kPclStagesAbi) {
    call->error = "plugin interface " + std::to_string(rasor::kPclStagesAbi) + ", caller " + std::to_string(call->abi);
    return false;
  }
  // PCL reports on its console; RASOR reports through its errors, one line each.
  static const bool quiet = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
  (void)quiet;
  try {
    return body();
  } catch (const std::exception& e) {
    call->error = e.what();
  } catch (...) {
    call->error = "unknown exception";
  }
  return false;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) bool rasor_pcl_supervoxel_lccp_v1(rasor::SupervoxelLccpCall* call) {
  return guarded(call, [call] {
    const rasor::SupervoxelLccpSettings& c = *call->settings;
    const auto& cloud = *call->cloud;
    pcl::SupervoxelClustering<PointT> supervoxels(c.voxel_resolution, c.seed_resolution);
    // The voxel cloud is unorganized; the single-camera depth compression is for raw organized frames.
    supervoxels.setUseSingleCameraTransform(false);
    supervoxels.setInputCloud(cloud);
    supervoxels.setColorImportance(c.colour_importance);
    supervoxels.setSpatialImportance(c.spatial_importance);
    supervoxels.setNormalImportance(c.normal_importance);
    std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> clusters;
    supervoxels.extract(clusters);
    if (c.refine_iterations > 0 && !clusters.empty()) supervoxels.refineSupervoxels(c.refine_iterations, clusters);
    std::multimap<std::uint32_t, std::uint32_t> adjacency;
    supervoxels.getSupervoxelAdjacency(adjacency);
    call->result.supervoxels = clusters.size();
    if (!call->stage(call->context, "supervoxels", 0.4)) return call->stopped = true, false;
    if (clusters.empty()) return true;

    pcl::LCCPSegmentation<PointT> lccp;
    lccp.setConcavityToleranceThreshold(c.concavity_tolerance);
    lccp.setSanityCheck(c.sanity_check);
    lccp.setSmoothnessCheck(c.smoothness_check, c.voxel_resolution, c.seed_resolution, c.smoothness_threshold);
    lccp.setKFactor(c.k_factor);
    lccp.setMinSegmentSize(c.min_segment_size);
    lccp.setInputSupervoxels(clusters, adjacency);
    lccp.segment();
    std::map<std::uint32_t, std::uint32_t> sv_to_segment;
    lccp.getSupervoxelToSegmentMap(sv_to_segment);
    if (!call->stage(call->context, "lccp", 0.7)) return call->stopped = true, false;

    // getLabeledCloud has one entry per input point, in order; label 0 = no supervoxel.
    const auto labelled = supervoxels.getLabeledCloud();
    const std::size_t n = std::min(cloud->size(), labelled->size());
    call->result.labelled = n;
    call->result.segment.assign(cloud->size(), 0);
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint32_t sv = labelled->points[v].label;
      const auto it = sv_to_segment.find(sv);
      if (sv != 0 && it != sv_to_segment.end()) call->result.segment[v] = it->second + 1;  // LCCP may use id 0
    }
    return true;
  });
}

extern "C" __attribute__((visibility("default"))) bool rasor_pcl_vfh_v1(rasor::VfhCall* call) {
  return guarded(call, [call] {
    pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PointCloud<pcl::Normal>::Ptr nrm(new pcl::PointCloud<pcl::Normal>);
    const auto& points = *call->points;
    const auto& normals = *call->normals;
    xyz->reserve(points.size());
    nrm->reserve(points.size());
    for (std::size_t i = 0; i < points.size() && i < normals.size(); ++i) {
      xyz->push_back(pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z()));
      pcl::Normal n;
      n.normal_x = normals[i].x();
      n.normal_y = normals[i].y();
      n.normal_z = normals[i].z();
      n.curvature = 0.f;
      nrm->push_back(n);
    }
    xyz->width = nrm->width = static_cast<std::uint32_t>(xyz->size());
    xyz->height = nrm->height = 1;
    xyz->is_dense = nrm->is_dense = true;

    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setInputCloud(xyz);
    vfh.setInputNormals(nrm);
    // VFH itself uses no neighbourhoods, but PCL's Feature insists on a search object; brute force
    // costs nothing to set up (a k-d tree would be built for nothing: 0.1 ms per segment).
    vfh.setSearchMethod(pcl::search::BruteForce<pcl::PointXYZ>::Ptr(new pcl::search::BruteForce<pcl::PointXYZ>(false)));
    vfh.setViewPoint(0.f, 0.f, 0.f);
    vfh.setFillSizeComponent(call->size_component);
    vfh.setNormalizeBins(true);
    vfh.setNormalizeDistance(false);  // with the size component on: absolute distances (cm bins)
    pcl::PointCloud<pcl::VFHSignature308> sig;
    vfh.compute(sig);
    call->found = sig.size() == 1;
    if (call->found)
      for (std::size_t b = 0; b < call->histogram.size(); ++b) call->histogram[b] = sig.points[0].histogram[b];
    return true;
  });
}
