// rasor-cli train-selector / select: automatic choice of algorithm and parameter set per scene
// (core/selection). train-selector reads the same results folders as analyze, labels every scene
// with its best generic set, reports leave-one-out figures for every classifier kind and writes
// the selector of the chosen kind; select describes a scan and prints the selector's choice.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/io/scene.h"
#include "core/selection/selector.h"

namespace rasor::cli {

namespace {

// Progress only on a terminal: a log (or a test) keeps one line per failure.
class StderrProgress : public ProgressSink {
 public:
  void report(double fraction, const std::string& stage) override {
    if (!tty_) return;
    std::fprintf(stderr, "\r%s %3.0f%%", stage.c_str(), 100 * fraction);
    if (fraction >= 1.0) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_ = isatty(fileno(stderr));
};

}  // namespace

void addSelectCommands(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("train-selector", "Train the automatic algorithm selector on sweep results (one folder per algorithm)");
    static std::vector<std::string> folders;
    static std::string out, classifier = "auto";
    static int k = 3;
    static std::uint64_t seed = 1;
    static AnalysisOptions options;
    cmd->add_option("results", folders, "Results folders written by rasor-cli sweep over the same scenes")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("-o,--out", out, "Selector file to write (JSON)")->required();
    cmd->add_option("--classifier", classifier,
                    "Classifier kind: knn, centroid, single, opencv-knn, svm, rtrees, boost, xgboost, or auto (the hand-written "
                    "kind and k with the best leave-one-out mean; single wins ties)")
        ->capture_default_str();
    cmd->add_option("--seed", seed, "Seed of the library classifiers (same data and seed, same selector file)")->capture_default_str();
    cmd->add_option("-k", k, "Neighbours of the knn and opencv-knn classifiers (auto tries knn with 1, 3, 5 and 8)")->check(CLI::Range(1, 100))->capture_default_str();
    cmd->add_option("--score", options.score, "Score the labels come from (default: the first recorded)");
    cmd->add_option("--max-sets", options.generic.max_sets, "Generic sets (candidates) per algorithm")->check(CLI::Range(1, 100))->capture_default_str();
    cmd->callback([] {
      std::vector<StoredSweep> sweeps;
      std::vector<AlgorithmAnalysis> analyses;
      for (const auto& f : folders) {
        sweeps.push_back(ResultStore::load(f));
        analyses.push_back(analyzeSweep(sweeps.back(), options));
      }
      StderrProgress progress;
      const SelectorData data = selectorData(sweeps, analyses, &progress);
      std::printf("%zu scenes, %zu candidates, score %s\n", data.scenes.size(), data.candidates.size(), data.score.c_str());
      // Single first, so that a tie keeps the simplest selector.
      std::vector<std::pair<std::string, int>> tries = {{"single", 1}};
      if (classifier == "auto") {
        for (int kk : {1, 3, 5, 8}) tries.emplace_back("knn", kk);
        tries.emplace_back("centroid", 1);
      } else {
        makeClassifier(classifier, k, seed);  // unknown kinds fail before any work
        tries = {{classifier, k}};
        if (classifier != "single") tries.insert(tries.begin(), {"single", 1});
      }
      nlohmann::json evals = nlohmann::json::object();
      std::pair<std::string, int> pick = tries.back();
      double pick_mean = -INFINITY;
      for (const auto& [kind, kk] : tries) {
        const SelectorEvaluation e = leaveOneOut(data, kind, kk, seed);
        const std::string label = kind == "knn" || kind == "opencv-knn" ? kind + " k=" + std::to_string(kk) : kind;
        std::printf("leave-one-out %-9s: mean %s %.4f (best single set %s %.4f, oracle %.4f); %.0f %% of scenes within 99 %% of their best\n",
                    label.c_str(), data.score.c_str(), e.mean_chosen, e.best_single.c_str(), e.mean_best_single, e.mean_oracle, 100 * e.hit_rate);
        evals[label] = e.toJson(data);
        if (classifier == "auto" ? e.mean_chosen > pick_mean + 1e-9 : kind == classifier) pick = {kind, kk}, pick_mean = e.mean_chosen;
      }
      AlgorithmSelector sel = AlgorithmSelector::train(data, pick.first, pick.second, seed);
      sel.evaluation = {{"leave_one_out", evals}, {"results", folders}, {"classifier", pick.first}, {"k", pick.second}, {"seed", seed}};
      sel.save(out);
      std::printf("wrote %s (%s classifier%s)\n", out.c_str(), pick.first.c_str(),
                  pick.first == "knn" || pick.first == "opencv-knn" ? (", k = " + std::to_string(pick.second)).c_str() : "");
    });
  }
  {
    auto* cmd = app.add_subcommand("select", "Print the algorithm and parameter set a selector chooses for a scan");
    static std::string selector, input, params_out;
    static std::size_t scan_index = 0;
    static bool as_json = false;
    cmd->add_option("--selector", selector, "Selector file from rasor-cli train-selector")->required();
    cmd->add_option("-i,--input", input, "PCD/PLY file or scene")->required();
    cmd->add_option("--scan", scan_index, "Scan index within a scene");
    cmd->add_option("--write-params", params_out, "Also write the chosen parameter set to this file");
    cmd->add_flag("--json", as_json, "Print JSON");
    cmd->callback([] {
      const AlgorithmSelector sel = AlgorithmSelector::load(selector);
      const Scan scan = openScene(input).scan(scan_index);
      const SceneFeatures f = describeScene(scan);
      const ParameterSet& p = sel.choose(f);
      if (!params_out.empty()) p.save(params_out);
      if (as_json) {
        nlohmann::json feats = nlohmann::json::object();
        for (std::size_t i = 0; i < f.values.size(); ++i) feats[SceneFeatures::names()[i]] = f.values[i];
        std::cout << nlohmann::json{{"input", input}, {"choice", p.toJson()}, {"features", feats}}.dump(2) << "\n";
      } else {
        std::cout << input << ": " << p.algorithm() << " with " << p.name() << "\n";
      }
    });
  }
}

}  // namespace rasor::cli
