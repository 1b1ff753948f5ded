#pragma once
/// The chooser behind `segment -a auto`: several complementary candidate segmentations of one
/// scan (algorithms and parameter sets) are scored WITHOUT ground truth from what RASOR can
/// measure on an unlabelled scan, and the best-scored candidate is returned.
///
/// What is measured per candidate (candidateFeatureNames):
///  - consensus: the overlap F (UOIS definition, Hungarian-matched objects) of the candidate's
///    objects with every other candidate's; heterogeneous algorithms fail in different ways, so the
///    candidate that the others agree with is rarely the broken one;
///  - plausibility of its segments: object count relative to the candidates' median, share of
///    tiny fragments, share of the largest object (under-segmentation);
///  - the learned grouping model's agreement with the candidate's objects and boundaries
///    (grouping::agreement: P(same object) of the patch pairs it joins, 1 - P of those it cuts);
///  - the scene description of core/selection (scene_features.h) for the "scene" chooser.
///
/// The chooser's weights are fitted on labelled scans (the leave-one-category-out protocol fits
/// them per fold on the training categories; `make auto-chooser` fits the shipped file on all 45
/// mOSD learn scans). Chooser kinds, exchangeable in one file:
///  - "consensus": a default candidate (the one most often within 99 % of a training scan's best
///    F) that is left only when another candidate's predicted gain over it exceeds a margin; the
///    gain is a ridge regression (no intercept, so no candidate is favoured by its identity) of
///    the clipped true F difference on the difference of the standardised features; ridge and
///    margin are chosen by leave-one-category-out inside the training scans. Each standardised
///    feature difference is clamped to the range it had in training: a linear fit knows nothing
///    of differences it never saw, and on scans unlike the training ones (furniture, clutter)
///    those are where its predictions went wrong;
///  - "scene": the scene-description classifier of selector.h (k nearest scenes' candidate
///    scores, classifier.h) - the thesis' selector, kept as one exchangeable chooser;
///  - "single": always the candidate with the best mean F in training.
///
/// File (JSON, written atomically): {"format": "rasor-auto-chooser", "version": 3,
/// "candidates": [{"label", "set"}], "features": [names], "consensus": {"default", "scale",
/// "weights", "delta_lo", "delta_hi", "margin", "ridge"}, "scene": classifier JSON, "single":
/// index, "trained_on": text}. Versions 1 (per-candidate biases, mean relative F) and 2 (no
/// feature ranges) are refused with a FormatError.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/selection/classifier.h"

namespace rasor {

/// Labels of auto's default candidates (chosen by design for complementary failure modes, never
/// per scan): an algorithm name stands for its schema defaults, anything else for
/// resources/parameter-sets/<label>.json. With `grouping` these are the candidates of the shipped
/// chooser (resources/auto/chooser.json, `make auto-chooser`); without, those of a build or a
/// protocol run that has no grouping model.
const std::vector<std::string>& defaultAutoCandidateLabels(bool grouping = true);
/// The parameter set a candidate label stands for (see above). IoError naming the file when a
/// set file is missing, AlgorithmError for an unknown algorithm.
ParameterSet candidateSet(const std::string& label);

/// Overlap F (UOIS: Hungarian matching of objects by pair F, precision / recall pooled over the
/// matched pixels) between two object-label images of equal size (0 = no object). Symmetric.
/// 1 when neither has an object, 0 when only one has. Far cheaper than evaluateSegmentation
/// (no boundaries, no VI): the consensus features need it for every pair of candidates.
double overlapF(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b);

/// Names of the per-candidate features, in order.
const std::vector<std::string>& candidateFeatureNames();

/// Per candidate, its feature row (candidateFeatureNames) from the object-label images of every
/// candidate segmentation of one scan (`labels[c]`, all of the scan's size); `agreement` (empty,
/// or one per candidate) the grouping model's agreement with each candidate
/// (grouping::agreement), 0.5 (no evidence) when empty.
std::vector<std::vector<double>> candidateFeatures(const std::vector<const std::vector<std::uint32_t>*>& labels,
                                                   const std::vector<double>& agreement = {});

/// One labelled training scan for the chooser.
struct ChooserSample {
  std::vector<std::vector<double>> features;  ///< per candidate (candidateFeatures)
  std::vector<double> scene;                  ///< describeScene(scan).values
  std::vector<double> truth_f;                ///< per candidate: true overlap F against ground truth
  std::string group;  ///< e.g. the mOSD category: the folds of the consensus chooser's inner cross-validation
};

class AutoChooser {
 public:
  /// Chooser kinds, in listing order ("consensus" is the default).
  static const std::vector<std::string>& kinds();

  /// File format version this build reads and writes.
  static constexpr int kVersion = 3;
  /// Margin that the consensus chooser never exceeds: always the default candidate.
  static constexpr double kNeverSwitch = 1e9;
  /// The ridge strengths and switching margins the consensus fit chooses among.
  static const std::vector<double>& ridgeGrid();
  static const std::vector<double>& marginGrid();

  /// Fits every kind on `samples` for `candidates` (labels name them in reports). ParameterError
  /// when there is no sample, no candidate or a sample of the wrong shape. The consensus chooser
  /// picks its ridge and margin by leave-one-group-out over the samples' groups (ridge 1,
  /// margin 0 with one group). The scene chooser uses the scene classifier `scene_kind`
  /// (classifierKinds(), with `k` and `seed`).
  static AutoChooser fit(const std::vector<ParameterSet>& candidates, const std::vector<std::string>& labels,
                         const std::vector<ChooserSample>& samples, int k = 5, const std::string& scene_kind = "knn",
                         std::uint64_t seed = 1);

  /// Index of the chosen candidate for one scan, by chooser `kind`. ParameterError for an
  /// unknown kind or features of the wrong shape.
  int choose(const std::string& kind, const std::vector<std::vector<double>>& features,
             const std::vector<double>& scene) const;
  /// The consensus chooser's predicted F gain of each candidate over its default (0 for it).
  std::vector<double> predictedGain(const std::vector<std::vector<double>>& features) const;
  /// The consensus choice from predictedGain's output: the default unless some candidate's gain
  /// exceeds the margin, then the best one. choose("consensus", f) is choiceFromGain(predictedGain(f)).
  int choiceFromGain(const std::vector<double>& gain) const;
  int defaultCandidate() const { return default_; }
  double margin() const { return margin_; }
  /// True when the consensus chooser always keeps its default (margin kNeverSwitch).
  bool neverSwitches() const { return margin_ >= kNeverSwitch; }
  double ridge() const { return ridge_; }

  const std::vector<ParameterSet>& candidates() const { return candidates_; }
  const std::vector<std::string>& labels() const { return labels_; }
  std::string trained_on;  ///< free text stored with the file (which scans)

  nlohmann::json toJson() const;
  void save(const std::string& path) const;
  /// IoError for a missing file, FormatError naming the file and the field for anything else.
  static AutoChooser load(const std::string& path);
  /// The shipped chooser, resources/auto/chooser.json under resourceRoot() (loaded once; throws
  /// as load() when the file is missing or broken).
  static const AutoChooser& shipped();
  static std::string shippedPath();

 private:
  std::vector<ParameterSet> candidates_;
  std::vector<std::string> labels_;
  int default_ = 0;
  std::vector<double> scale_, weights_;
  std::vector<double> delta_lo_, delta_hi_;  ///< training range of each standardised feature difference
  double margin_ = 0.0, ridge_ = 1.0;
  int single_ = 0;
  std::shared_ptr<SceneClassifier> scene_;
};

}  // namespace rasor
