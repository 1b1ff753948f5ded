// rasor-cli evaluate --gt FILE|DIR --pred FILE|DIR: UOIS-style metrics of predictions against
// ground truth, per scan, as the mean, and per mOSD category. The logic lives in
// core/scoring/evaluate.h; this file only parses options and prints.
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/scoring/evaluate.h"

namespace rasor::cli {

namespace {
std::string listNames(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 8; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 8) s += ", ...";
  return s;
}
}  // namespace

void addEvaluateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("evaluate", "Compare segmentation results with ground truth (UOIS overlap/boundary metrics)");
  static std::string gt, pred, pred_field = "label";
  static bool as_json = false;
  cmd->add_option("--gt", gt, "Ground-truth scan (PCD/PLY with a mOSD-style label field) or folder of them")->required();
  cmd->add_option("--pred", pred, "Prediction PCD written by `rasor-cli segment`, or folder; paired with --gt by file name")
      ->required();
  cmd->add_option("--pred-field", pred_field, "Prediction field holding object ids (0 = none), taken as-is")
      ->capture_default_str();
  cmd->add_flag("--json", as_json, "Print JSON instead of a table");
  cmd->callback([] {
    const EvaluationReport report = evaluatePaths(gt, pred, pred_field);
    if (!report.unpaired_gt.empty())
      std::cerr << "rasor-cli: warning: " << report.unpaired_gt.size()
                << " ground-truth file(s) have no prediction and are not scored: " << listNames(report.unpaired_gt) << "\n";
    if (!report.unpaired_pred.empty())
      std::cerr << "rasor-cli: warning: " << report.unpaired_pred.size()
                << " prediction file(s) have no ground truth: " << listNames(report.unpaired_pred) << "\n";
    if (as_json)
      std::cout << toJson(report).dump(2) << "\n";
    else
      std::cout << formatTable(report);
  });
}

}  // namespace rasor::cli
