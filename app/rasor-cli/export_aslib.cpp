// rasor-cli export-aslib: sweep results as an ASlib scenario folder (core/selection/aslib.h).
#include <filesystem>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/experiments/store.h"
#include "core/selection/aslib.h"

namespace rasor::cli {

void addExportAslibCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("export-aslib",
                                 "Write sweep results as an ASlib algorithm-selection scenario (ARFF files, "
                                 "folds = scene groups)");
  static std::vector<std::string> folders;
  static std::string out, score = "overlap_f", id;
  cmd->add_option("sweeps", folders, "Sweep result folders (rasor-cli sweep), one per algorithm")->required();
  cmd->add_option("-o,--out", out, "Scenario folder to write")->required();
  cmd->add_option("--score", score, "Sweep score used as the performance measure")->capture_default_str();
  cmd->add_option("--id", id, "scenario_id (default: the output folder's name)");
  cmd->callback([] {
    std::vector<StoredSweep> sweeps;
    for (const auto& f : folders) sweeps.push_back(ResultStore::load(f));
    const std::string scenario = id.empty() ? std::filesystem::path(out).filename().string() : id;
    const AslibSummary s = exportAslib(sweeps, score, out, scenario);
    std::cout << out << ": ASlib scenario '" << scenario << "' with " << s.algorithms << " algorithms, " << s.instances
              << " instances, " << s.runs << " runs, " << s.folds << " folds\n";
  });
}

}  // namespace rasor::cli
