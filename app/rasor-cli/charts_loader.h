#pragma once
/// Chart export through the chart plugin (widgets/charts/charts_plugin.h), loaded on first use,
/// so rasor-cli itself links no Qt.
#include <string>
#include <vector>

#include "core/experiments/analysis.h"

namespace rasor::cli {

/// Writes the charts of `analyses` into `folder` (see charts::exportAnalysisCharts) and returns
/// the file bases. Throws Error naming the plugin file when it is missing or does not match this
/// build, IoError naming the chart file when one cannot be written.
std::vector<std::string> exportAnalysisCharts(const std::vector<AlgorithmAnalysis>& analyses, const CombinedProfile* combined,
                                              const VoteOptions& vote, const std::string& folder);

}  // namespace rasor::cli
