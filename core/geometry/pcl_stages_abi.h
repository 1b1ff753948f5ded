#pragma once
/// The calls between core/geometry/pcl_stages.cpp and the PCL stage plugin. Plain C entry
/// points with C++ data: both sides come from the same sources and compiler. Only PCL and std
/// types cross, so the plugin needs no RASOR symbol from the program that loads it (the tests and
/// the GUI export none); errors come back as text.
#include <string>

#include "core/geometry/pcl_stages.h"

namespace rasor {

/// Bumped whenever a call structure changes layout.
constexpr int kPclStagesAbi = 1;

struct SupervoxelLccpCall {
  int abi = kPclStagesAbi;
  const Cloud::Ptr* cloud = nullptr;
  const SupervoxelLccpSettings* settings = nullptr;
  /// Called between the stages; returns false to stop (the caller keeps the reason).
  bool (*stage)(void* context, const char* name, double fraction) = nullptr;
  void* context = nullptr;
  SupervoxelLccpResult result;
  bool stopped = false;
  std::string error;  ///< set when the call returns false and not stopped
};

struct VfhCall {
  int abi = kPclStagesAbi;
  const std::vector<Eigen::Vector3f>* points = nullptr;
  const std::vector<Eigen::Vector3f>* normals = nullptr;
  bool size_component = false;
  std::array<float, 308> histogram{};
  bool found = false;
  std::string error;
};

}  // namespace rasor

#define RASOR_PCL_STAGES_PLUGIN "librasor_pcl_stages.so"
#define RASOR_PCL_SUPERVOXEL_LCCP_ENTRY "rasor_pcl_supervoxel_lccp_v1"
#define RASOR_PCL_VFH_ENTRY "rasor_pcl_vfh_v1"
using RasorSupervoxelLccpFn = bool (*)(rasor::SupervoxelLccpCall*);
using RasorVfhFn = bool (*)(rasor::VfhCall*);
