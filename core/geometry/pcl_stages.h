#pragma once
/// The two stages RASOR takes from PCL's heavy modules: SupervoxelClustering + LCCPSegmentation
/// (pcl_segmentation, for `lccp`) and VFHEstimation (pcl_features, for recognition). They run in
/// a plugin (pcl_stages_plugin.cpp, librasor_pcl_stages.so) loaded on first use: those two
/// libraries carry about 100,000 symbol relocations, 60 ms of every process start, which
/// `rasor-cli algorithms`, `info` or `segment -a cbs` would otherwise pay without using them.
/// The plugin uses only PCL, so any program can load it.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/point_types.h"

namespace rasor {

/// SupervoxelClustering and LCCPSegmentation settings (lccp.h has their meaning and units).
struct SupervoxelLccpSettings {
  float voxel_resolution = 0.0075f, seed_resolution = 0.03f;  ///< m
  float colour_importance = 0.f, spatial_importance = 1.f, normal_importance = 4.f;
  int refine_iterations = 0;
  float concavity_tolerance = 10.f;  ///< deg
  bool sanity_check = false;
  bool smoothness_check = false;
  float smoothness_threshold = 0.1f;
  std::uint32_t k_factor = 0;  ///< 0: no extended convexity
  std::uint32_t min_segment_size = 0;
};

/// Per point of the input cloud, in order: 0 when no supervoxel reached it or its supervoxel
/// has no segment, else LCCP segment id + 1. `labelled` is how many leading points PCL labelled
/// (the rest are neither labelled nor missing). `supervoxels` counts PCL's supervoxels.
struct SupervoxelLccpResult {
  std::vector<std::uint32_t> segment;
  std::size_t labelled = 0;
  std::size_t supervoxels = 0;
};

/// Supervoxels, then LCCP, on `cloud` (unorganized; the single-camera transform is off).
/// `stage(name, fraction)` is called after each of the two ("supervoxels" 0.4, "lccp" 0.7; the
/// latter only when there are supervoxels); an exception it throws (cancel) propagates. Throws
/// Error naming the plugin when it cannot be loaded, AlgorithmError when PCL fails.
SupervoxelLccpResult supervoxelLccp(const Cloud::Ptr& cloud, const SupervoxelLccpSettings& settings,
                                    const std::function<void(const char*, double)>& stage);

/// PCL's VFH of one cluster (viewpoint at the origin, normalised bins, absolute distances):
/// `points` and their unit `normals`; `size_component` fills the size bins. False when PCL
/// returns no signature. Throws as supervoxelLccp.
bool vfhSignature(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                  bool size_component, std::array<float, 308>& histogram);

}  // namespace rasor
