// The chart plugin's entry point (charts_plugin.h). Errors do not cross the boundary as
// exceptions: they come back as strings, so the caller never depends on the two sides agreeing
// on exception type identity.
#include "widgets/charts/charts_plugin.h"

#include <exception>

#include "core/common/error.h"
#include "widgets/charts/sweep_charts.h"

extern "C" __attribute__((visibility("default"))) bool rasor_charts_export_analysis_v1(rasor::charts::ExportCall* call) {
  if (!call) return false;
  if (call->abi != rasor::charts::kPluginAbi || call->version != RASOR_VERSION) {
    call->error_field = "plugin";
    call->error_message = "chart plugin of RASOR " RASOR_VERSION " (interface " + std::to_string(rasor::charts::kPluginAbi) +
                          ") called by RASOR " + call->version + " (interface " + std::to_string(call->abi) +
                          "): install matching versions";
    return false;
  }
  try {
    rasor::charts::ensureGuiApplication();
    const auto bases = rasor::charts::exportAnalysisCharts(*call->analyses, call->combined, *call->vote,
                                                           QString::fromStdString(call->folder));
    for (const auto& b : bases) call->bases.push_back(b.toStdString());
    return true;
  } catch (const rasor::Error& e) {
    call->error_file = e.source();
    call->error_field = e.field();
    call->error_message = e.problem();
  } catch (const std::exception& e) {
    call->error_file = call->folder;
    call->error_message = e.what();
  }
  return false;
}
