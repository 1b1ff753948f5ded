#pragma once
/// The one call between rasor-cli and its chart plugin (librasor_charts_plugin.so, built from
/// widgets/charts). The plugin links Qt; rasor-cli does not, so only `analyze` pays for loading
/// Qt (about 50 shared libraries), and only when it draws charts. Plain C entry point, C++ data:
/// both sides are built from the same sources by the same compiler, and the plugin refuses a
/// call from a different RASOR version.
#include <string>
#include <vector>

#include "core/experiments/analysis.h"

namespace rasor::charts {

/// Bumped whenever ExportCall changes layout.
constexpr int kPluginAbi = 1;

/// The arguments and results of exportAnalysisCharts (sweep_charts.h) across the plugin boundary.
struct ExportCall {
  int abi = kPluginAbi;
  std::string version;  ///< RASOR_VERSION of the caller
  const std::vector<AlgorithmAnalysis>* analyses = nullptr;
  const CombinedProfile* combined = nullptr;  ///< may be null
  const VoteOptions* vote = nullptr;
  std::string folder;
  // Results
  std::vector<std::string> bases;  ///< file bases written (<base>.png and <base>.svg)
  std::string error_file, error_field, error_message;  ///< set when the call returns false
};

}  // namespace rasor::charts

/// Name of the entry point the plugin exports (dlsym).
#define RASOR_CHARTS_PLUGIN_ENTRY "rasor_charts_export_analysis_v1"
/// Signature of the entry point: true on success; false with `error_*` filled.
using RasorChartsExportFn = bool (*)(rasor::charts::ExportCall*);
