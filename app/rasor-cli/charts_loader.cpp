#include "app/rasor-cli/charts_loader.h"

#include "core/common/error.h"
#include "core/common/plugin.h"
#include "widgets/charts/charts_plugin.h"

namespace rasor::cli {

std::vector<std::string> exportAnalysisCharts(const std::vector<AlgorithmAnalysis>& analyses, const CombinedProfile* combined,
                                              const VoteOptions& vote, const std::string& folder) {
  const auto entry = reinterpret_cast<RasorChartsExportFn>(
      pluginSymbol("librasor_charts_plugin.so", RASOR_CHARTS_PLUGIN_ENTRY, "chart plugin"));
  charts::ExportCall call;
  call.version = RASOR_VERSION;
  call.analyses = &analyses;
  call.combined = combined;
  call.vote = &vote;
  call.folder = folder;
  if (!entry(&call)) {
    if (call.error_field == "plugin") throw Error("librasor_charts_plugin.so", "plugin", call.error_message);
    throw IoError(call.error_file, call.error_field, call.error_message);
  }
  return call.bases;
}

}  // namespace rasor::cli
