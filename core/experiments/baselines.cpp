#include "core/experiments/baselines.h"

#include "core/common/error.h"
#include "core/common/plugin.h"
#include "core/experiments/baseline_plugin.h"

namespace rasor {

const std::vector<std::string>& baselineNames() {
  static const std::vector<std::string> names{"pcl-euclidean", "pcl-rgrgb", "pcl-rgrgb-full", "pcl-lccp"};
  return names;
}

bool isBaseline(const std::string& name) {
  for (const auto& n : baselineNames())
    if (n == name) return true;
  return false;
}

std::string baselineDescription(const std::string& name) {
  if (name == "pcl-euclidean")
    return "PCL tabletop pipeline: NaN removal, crop box, VoxelGrid, RANSAC plane, convex hull, prism, "
           "EuclideanClusterExtraction";
  if (name == "pcl-rgrgb") return "PCL dominant-plane support removal plus RegionGrowingRGB on the voxel grid";
  if (name == "pcl-rgrgb-full")
    return "PCL dominant-plane support removal plus RegionGrowingRGB on every cropped point (no voxel grid)";
  if (name == "pcl-lccp")
    return "PCL dominant-plane support removal plus SupervoxelClustering and LCCPSegmentation with the values of "
           "PCL's LCCP example, on every cropped point";
  return "";
}

Segmentation runBaseline(const std::string& name, const Scan& scan, const BaselineParams& params) {
  if (!isBaseline(name))
    throw AlgorithmError("", name, "unknown baseline; known: pcl-euclidean, pcl-rgrgb, pcl-rgrgb-full, pcl-lccp");
  const auto entry = reinterpret_cast<RasorPclBaselinesFn>(
      pluginSymbol("librasor_pcl_baselines.so", RASOR_PCL_BASELINES_ENTRY, "PCL baseline plugin"));
  BaselineCall call;
  call.version = RASOR_VERSION;
  call.name = &name;
  call.scan = &scan;
  call.params = &params;
  if (!entry(&call)) {
    if (call.error_field == "plugin") throw Error("librasor_pcl_baselines.so", "plugin", call.error_message);
    throw AlgorithmError(call.error_source, call.error_field, call.error_message);
  }
  return std::move(call.result);
}

}  // namespace rasor
