#include "app/rasor-cli/charts_loader.h"

#include <dlfcn.h>

#include <filesystem>

#include "core/common/build_info.h"
#include "core/common/error.h"
#include "widgets/charts/charts_plugin.h"

namespace rasor::cli {

namespace {

/// Loaded once and never unloaded: the plugin keeps a QApplication until the process exits.
RasorChartsExportFn entryPoint() {
  static const RasorChartsExportFn fn = [] {
    const std::string path = (std::filesystem::path(pluginDir()) / "librasor_charts_plugin.so").string();
    if (!std::filesystem::exists(path))
      throw Error(path, "plugin", "chart plugin not found (set RASOR_PLUGIN_DIR, or use --no-charts)");
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!handle) {
      const char* why = dlerror();
      throw Error(path, "plugin", std::string("cannot load the chart plugin: ") + (why ? why : "unknown error"));
    }
    auto* entry = reinterpret_cast<RasorChartsExportFn>(dlsym(handle, RASOR_CHARTS_PLUGIN_ENTRY));
    if (!entry) throw Error(path, "plugin", "not a chart plugin of this RASOR: no " RASOR_CHARTS_PLUGIN_ENTRY);
    return entry;
  }();
  return fn;
}

}  // namespace

std::vector<std::string> exportAnalysisCharts(const std::vector<AlgorithmAnalysis>& analyses, const CombinedProfile* combined,
                                              const VoteOptions& vote, const std::string& folder) {
  charts::ExportCall call;
  call.version = RASOR_VERSION;
  call.analyses = &analyses;
  call.combined = combined;
  call.vote = &vote;
  call.folder = folder;
  if (!entryPoint()(&call)) {
    if (call.error_field == "plugin") throw Error(pluginDir(), "plugin", call.error_message);
    throw IoError(call.error_file, call.error_field, call.error_message);
  }
  return call.bases;
}

}  // namespace rasor::cli
