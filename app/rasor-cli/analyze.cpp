// rasor-cli analyze: score matrices, performance profiles, voting, generic parameter sets and the
// combined profile of one or more sweep results folders (core/experiments/analysis.h), with CSV,
// JSON and PNG/SVG charts (widgets/charts, rendered offscreen by the chart plugin).
#include <filesystem>
#include <iostream>
#include <map>

#include "app/rasor-cli/commands.h"
#include "core/common/atomic_file.h"
#include "core/experiments/analysis.h"
#include "app/rasor-cli/charts_loader.h"

namespace rasor::cli {

namespace fs = std::filesystem;

void addAnalyzeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("analyze", "Score matrix, profiles, voting, generic parameter sets and the combined "
                                            "profile of sweep results folders; CSV, JSON and PNG/SVG charts");
  static std::vector<std::string> folders;
  static std::string out, score;
  static AnalysisOptions options;
  static bool no_charts = false;
  cmd->add_option("results", folders, "Results folders written by rasor-cli sweep (one per algorithm)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--out", out, "Output folder (default: <first results folder>/analysis)");
  cmd->add_option("--score", options.score, "Score to analyse (default: the first recorded)");
  cmd->add_option("--vote-fraction", options.vote.vote_fraction, "A set gets a scene's vote at this fraction of the best")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--vote-threshold", options.vote.vote_threshold, "Minimum votes of a generic-set candidate")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--runoff-fraction", options.vote.runoff_fraction, "Run-off vote fraction among tied leaders")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--max-sets", options.generic.max_sets, "At most this many generic sets per algorithm")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--cover", options.generic.cover_percent, "A scene is covered at this % of its best score")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  cmd->add_flag("--no-charts", no_charts, "Skip the PNG/SVG charts");
  cmd->callback([] {
    const std::string out_dir = out.empty() ? (fs::path(folders.front()) / "analysis").string() : out;
    fs::create_directories(out_dir);
    std::vector<AlgorithmAnalysis> analyses;
    std::map<std::string, int> seen;
    nlohmann::json all = {{"analyses", nlohmann::json::array()}};
    for (const auto& f : folders) {
      const StoredSweep sweep = ResultStore::load(f);
      AlgorithmAnalysis a = analyzeSweep(sweep, options);
      if (seen[a.algorithm]++) a.algorithm += "-" + std::to_string(seen[a.algorithm]);  // unique file names
      const std::string base = (fs::path(out_dir) / a.algorithm).string();
      writeFileAtomic(base + "-matrix.csv", matrixCsv(a.matrix));
      writeFileAtomic(base + "-normalized.csv", matrixCsv(a.normalized));
      const auto files = writeGenericSets(a, (fs::path(out_dir) / "parameter-sets").string());
      std::cout << a.algorithm << " (" << f << "): " << a.experiments << "/" << a.expected << " experiments, "
                << a.matrix.rows() << " scenes x " << a.matrix.cols() << " sets, score " << a.matrix.score
                << ", mean " << a.mean_ms << " ms per segmentation\n";
      if (a.experiments < a.expected)
        std::cerr << "rasor-cli analyze: warning: " << f << " is incomplete (" << a.experiments << " of " << a.expected
                  << " experiments); missing cells are empty and vote for nobody; rerun rasor-cli sweep to finish\n";
      std::cout << "  votes: max " << a.votes.max_votes << ", " << a.votes.leaders.size() << " leaders";
      if (!a.votes.runoff_winners.empty()) std::cout << ", run-off winner " << a.sets[a.votes.runoff_winners.front()].name();
      std::cout << "\n  generic sets cover " << a.generic.covered << "/" << a.matrix.rows() << " scenes at >= "
                << options.generic.cover_percent << " % of their best:";
      for (std::size_t k = 0; k < a.generic.chosen.size(); ++k)
        std::cout << " " << a.generic_sets[k].name() << "=" << a.sets[a.generic.chosen[k]].name();
      std::cout << "\n";
      for (const auto& p : files) std::cout << "  wrote " << p << "\n";
      all["analyses"].push_back(toJson(a));
      analyses.push_back(std::move(a));
    }
    std::unique_ptr<CombinedProfile> combined;
    if (analyses.size() > 1) {
      combined = std::make_unique<CombinedProfile>(combineProfiles(analyses));
      all["combined"] = toJson(*combined);
      std::cout << "combined profile over " << combined->scenes.size() << " scenes:";
      for (std::size_t a = 0; a < combined->algorithms.size(); ++a)
        std::cout << " " << combined->algorithms[a] << " wins " << combined->wins[a];
      std::cout << "\n";
    }
    all["options"] = {{"score", options.score}, {"vote_fraction", options.vote.vote_fraction},
                      {"vote_threshold", options.vote.vote_threshold}, {"runoff_fraction", options.vote.runoff_fraction},
                      {"max_sets", options.generic.max_sets}, {"cover_percent", options.generic.cover_percent}};
    writeFileAtomic((fs::path(out_dir) / "analysis.json").string(), all.dump(2) + "\n");
    if (!no_charts) {
      const auto bases = exportAnalysisCharts(analyses, combined.get(), options.vote, out_dir);
      for (const auto& b : bases) std::cout << "chart " << b << ".png/.svg\n";
    }
    std::cout << "analysis written to " << out_dir << "\n";
  });
}

}  // namespace rasor::cli
