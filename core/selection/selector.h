#pragma once
/// Automatic choice of algorithm and parameter set per scene (the thesis' proposed next step,
/// chapter 5): the candidates are the generic parameter sets that sweeps and voting found for
/// each algorithm; every scene of the sweeps is labelled with the candidate that scored best on
/// it; a classifier (classifier.h, exchangeable) learns to map the scene description
/// (scene_features.h) to that label. A selector is judged by leave-one-out: each scene is
/// predicted by a selector trained on all the others, and the score of its choice is compared
/// with the best single candidate (what one fixed algorithm and set would give) and the oracle
/// (the best candidate of every scene).
///
/// Selector file (JSON, written atomically): {"format": "rasor-selector", "version": 1,
/// "score": name, "features": [names], "candidates": [parameter sets with algorithm],
/// "classifier": {"kind": ..., ...}, "evaluation": {...}}.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/experiments/analysis.h"
#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/selection/classifier.h"
#include "core/selection/scene_features.h"

namespace rasor {

/// One scene of the training data: its description and the score of every candidate on it.
struct SelectorScene {
  std::string name, group;
  SceneFeatures features;
  std::vector<double> scores;  ///< per candidate (mean over the scene's scans)
  /// Best candidate (lowest index among ties), -1 when every candidate scores <= 0.
  int best() const;
};

struct SelectorData {
  std::string score;
  std::vector<ParameterSet> candidates;  ///< generic sets of every analysed algorithm
  std::vector<SelectorScene> scenes;
};

/// Training data from sweep analyses of the same scenes (one per algorithm, same score): the
/// candidates are each analysis' generic sets, the scenes those of the first analysis that all
/// others share, the features those of each scene's first scan (`sweeps[i]` is the store behind
/// `analyses[i]`, for the scene paths). Throws Error when the analyses use different scores, have
/// no generic sets or share no scene; IoError when a scene's scan cannot be read.
SelectorData selectorData(const std::vector<StoredSweep>& sweeps, const std::vector<AlgorithmAnalysis>& analyses,
                          ProgressSink* progress = nullptr);

/// Leave-one-out result of one classifier kind.
struct SelectorEvaluation {
  std::string classifier;
  std::vector<int> chosen;           ///< per scene: predicted candidate
  double mean_chosen = 0;            ///< mean score of the predictions
  double mean_oracle = 0;            ///< mean of each scene's best candidate
  double mean_best_single = 0;       ///< mean of the candidate with the best mean
  std::string best_single;           ///< its name
  double hit_rate = 0;               ///< fraction of scenes whose choice is within 99 % of their best
  nlohmann::json toJson(const SelectorData& data) const;
};

/// Predicts every scene with a classifier (classifierKinds(), with `k` and `seed`) trained on the
/// other scenes.
SelectorEvaluation leaveOneOut(const SelectorData& data, const std::string& classifier, int k = 3, std::uint64_t seed = 1);

class AlgorithmSelector {
 public:
  AlgorithmSelector() = default;
  /// Trains on every scene of `data`. ParameterError when no candidate scores above 0 anywhere.
  static AlgorithmSelector train(const SelectorData& data, const std::string& classifier, int k = 3, std::uint64_t seed = 1);

  /// The candidate for a scan (its algorithm and parameter set).
  const ParameterSet& choose(const Scan& scan) const;
  /// The candidate for a precomputed description.
  const ParameterSet& choose(const SceneFeatures& features) const;

  const std::string& score() const { return score_; }
  const std::vector<ParameterSet>& candidates() const { return candidates_; }
  const SceneClassifier& classifier() const { return *classifier_; }
  nlohmann::json evaluation = nlohmann::json::object();  ///< stored with the file

  void save(const std::string& path) const;
  /// Reads a selector file: IoError (missing), FormatError naming the file and field, and
  /// ParameterError for candidates that do not fit their algorithm's schema.
  static AlgorithmSelector load(const std::string& path);

 private:
  std::string score_;
  std::vector<ParameterSet> candidates_;
  std::shared_ptr<SceneClassifier> classifier_;
};

}  // namespace rasor
