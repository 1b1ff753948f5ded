#pragma once
/// The one call between RASOR and the PCL baseline plugin (pcl_baselines.cpp, built as
/// librasor_pcl_baselines.so). Plain C entry point with C++ data: both sides come from the same
/// sources and compiler, and the plugin refuses a caller of another RASOR version.
#include <string>

#include "core/experiments/baselines.h"

namespace rasor {

/// Bumped whenever BaselineCall changes layout.
constexpr int kBaselinePluginAbi = 1;

struct BaselineCall {
  int abi = kBaselinePluginAbi;
  std::string version;  ///< RASOR_VERSION of the caller
  const std::string* name = nullptr;
  const Scan* scan = nullptr;
  const BaselineParams* params = nullptr;
  Segmentation result;  ///< set when the call returns true
  std::string error_source, error_field, error_message;  ///< set when it returns false
};

}  // namespace rasor

#define RASOR_PCL_BASELINES_ENTRY "rasor_pcl_baselines_run_v1"
using RasorPclBaselinesFn = bool (*)(rasor::BaselineCall*);
