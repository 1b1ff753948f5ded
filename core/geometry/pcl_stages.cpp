#include "core/geometry/pcl_stages.h"

#include <exception>

#include "core/common/error.h"
#include "core/common/plugin.h"
#include "core/geometry/pcl_stages_abi.h"

namespace rasor {

namespace {

template <typename Fn>
Fn entry(const char* symbol) {
  return reinterpret_cast<Fn>(pluginSymbol(RASOR_PCL_STAGES_PLUGIN, symbol, "PCL stage plugin"));
}

struct StageContext {
  const std::function<void(const char*, double)>* stage;
  std::exception_ptr error;
};

bool callStage(void* context, const char* name, double fraction) {
  auto* c = static_cast<StageContext*>(context);
  try {
    (*c->stage)(name, fraction);
    return true;
  } catch (...) {
    c->error = std::current_exception();
    return false;
  }
}

}  // namespace

SupervoxelLccpResult supervoxelLccp(const Cloud::Ptr& cloud, const SupervoxelLccpSettings& settings,
                                    const std::function<void(const char*, double)>& stage) {
  static const auto run = entry<RasorSupervoxelLccpFn>(RASOR_PCL_SUPERVOXEL_LCCP_ENTRY);
  StageContext context{&stage, nullptr};
  SupervoxelLccpCall call;
  call.cloud = &cloud;
  call.settings = &settings;
  call.stage = &callStage;
  call.context = &context;
  if (!run(&call)) {
    if (context.error) std::rethrow_exception(context.error);
    throw AlgorithmError("", "supervoxels", "PCL supervoxels + LCCP failed: " + call.error);
  }
  return std::move(call.result);
}

bool vfhSignature(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                  bool size_component, std::array<float, 308>& histogram) {
  static const auto run = entry<RasorVfhFn>(RASOR_PCL_VFH_ENTRY);
  VfhCall call;
  call.points = &points;
  call.normals = &normals;
  call.size_component = size_component;
  if (!run(&call)) throw AlgorithmError("", "vfh", "PCL VFH estimation failed: " + call.error);
  if (call.found) histogram = call.histogram;
  return call.found;
}

}  // namespace rasor
