#pragma once
/// The honest protocol for scenes RASOR has never seen (issue 12, part 1): leave-one-category-out
/// on the mOSD learn scans. Every method is fitted on three categories (parameter set, chooser
/// weights, classifier, feature scaling, models) and scored on the fourth; the figure is the mean
/// over the four folds with every scan weighted equally. The generated scenes of scenes/ are a
/// second, different domain: methods fitted on all of learn are scored there too.
///
/// Methods: every fixed algorithm ("euclidean", "cbs", ...) picks, inside each fold, the set a
/// sweep would pick: the best mean overlap F on the training categories among its schema
/// defaults and its shipped sets (resources/parameter-sets/); "auto" fits the chooser of
/// core/selection/auto_chooser.h per fold ("auto-scene" and "auto-single" the other chooser
/// kinds). Ties go to the first set (the defaults).
///
/// Cost: every (set, scan) segmentation is computed once, scored against ground truth and cached
/// with the features auto measures without ground truth; folds only re-fit on the cached values.
///
/// Lives in core/selection, not beside the other experiment drivers in core/experiments: it fits
/// and scores the auto chooser, which sits above them.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// Ground-truth score of one segmentation of one scan.
struct ScanScore {
  double f = 0;    ///< overlap F
  double p75 = 0;  ///< share of GT objects detected with pair F > 0.75
};

/// One scan of the protocol.
struct ProtocolScan {
  std::string name;      ///< "learn7", or "group/scene#k" for generated scans
  std::string category;  ///< fold (mOSD category) or the scene for generated scans
  std::string path;      ///< file or scene description
  std::size_t index = 0; ///< scan index within a scene description
};

namespace grouping {
class Model;
}

/// Everything the folds share, computed once: per (pool set, scan) the ground-truth score; per
/// scan the chooser's features of auto's candidates and the scene description.
///
/// Contexts: what depends on a learned grouping model (the `grouping` candidate's segmentation
/// and every candidate's grouping agreement) is kept per model, and a model is named by the set
/// of categories it was trained on (a bitmask over mosdCategories()). A method fitted on the
/// categories T scores a held-out scan with the model trained on T, and uses, for a training
/// scan of category j, the model trained on T without j, so that the chooser learns from
/// agreement values on scans the model did not see, as it will meet them on new scans.
/// Context 0 is the only one when the protocol runs without grouping.
struct ProtocolData {
  std::vector<ProtocolScan> scans;
  std::vector<ParameterSet> pool;        ///< every set any method may pick
  std::vector<std::string> pool_labels;  ///< "cbs" (defaults) or the set file's stem
  std::vector<std::vector<ScanScore>> scores;  ///< [pool set][scan] (unused for grouping sets)
  std::vector<std::size_t> auto_candidates;    ///< pool indices of auto's candidates, in order
  /// [scan][context][auto candidate][feature]
  std::vector<std::map<unsigned, std::vector<std::vector<double>>>> features;
  /// [scan][context]: score of the grouping segmentation with that context's model
  std::vector<std::map<unsigned, ScanScore>> grouping_scores;
  std::vector<std::vector<double>> scene;  ///< [scan] describeScene values
  /// Contexts to compute per scan (filled by the caller; {0} when empty).
  std::vector<std::vector<unsigned>> scan_contexts;
  /// Grouping models by context (empty without grouping).
  std::map<unsigned, std::shared_ptr<const grouping::Model>> models;
  double seconds = 0;  ///< wall-clock time to compute it

  /// True when grouping models take part.
  bool contextual() const { return !models.empty(); }
  /// The context of scan `i` for a method fitted on the categories `training` (see above).
  unsigned contextFor(unsigned training, std::size_t i) const;
  /// Score of pool set `set` on scan `i` in context `context`.
  const ScanScore& score(std::size_t set, std::size_t i, unsigned context) const;
};

/// Bit of a category in context masks (1 << index in mosdCategories()), 0 for others.
unsigned categoryBit(const std::string& category);

/// The pool: for every algorithm except auto its defaults and shipped sets, then any of
/// `auto_candidates` (labels as candidateSet) not yet in it.
void buildPool(ProtocolData& data, const std::vector<std::string>& algorithms,
               const std::vector<std::string>& auto_candidates);
/// Segments every scan with every pool set (`jobs` scans in parallel), scores and caches.
void computeProtocolData(ProtocolData& data, int jobs, ProgressSink* progress = nullptr);

/// What a method may see while it is fitted: the training scans only. Asking for any other scan
/// throws Error, so no method can look at the held-out fold.
class FoldTraining {
 public:
  FoldTraining(const ProtocolData& data, std::vector<std::size_t> training);
  const std::vector<std::size_t>& scans() const { return training_; }
  const ProtocolData& poolOnly() const { return data_; }  ///< use only pool / labels / candidates / models
  /// Categories of the training scans (context bitmask).
  unsigned categories() const { return mask_; }
  const ProtocolScan& scan(std::size_t i) const;
  const ScanScore& score(std::size_t set, std::size_t i) const;
  const std::vector<std::vector<double>>& features(std::size_t i) const;
  const std::vector<double>& scene(std::size_t i) const;
  const std::vector<ParameterSet>& pool() const { return data_.pool; }

 private:
  void check(std::size_t i) const;
  const ProtocolData& data_;
  std::vector<std::size_t> training_;
  std::vector<char> allowed_;
  unsigned mask_ = 0;
};

/// A fitted predictor.
class FittedMethod {
 public:
  virtual ~FittedMethod() = default;
  /// What the fit chose (e.g. the set's label), for the report.
  virtual std::string choice() const = 0;
  /// Score on scan `i` of `data` (cached segmentations where possible).
  virtual ScanScore score(const ProtocolData& data, std::size_t i) const = 0;
  /// Segments a new scan as score() did.
  virtual Segmentation predict(const Scan& scan) const = 0;
};

class ProtocolMethod {
 public:
  virtual ~ProtocolMethod() = default;
  virtual std::string name() const = 0;
  virtual std::unique_ptr<FittedMethod> fit(const FoldTraining& training) const = 0;
};

/// Known method names: the registered algorithms except auto and grouping, then grouping (a
/// model trained per fold) when built in, auto, auto-scene, auto-single.
std::vector<std::string> protocolMethodNames();
/// ParameterError listing the known names for an unknown one.
std::unique_ptr<ProtocolMethod> makeProtocolMethod(const std::string& name);

/// Scan indices of each category, in `categories` order (the folds). Scans of other categories
/// belong to no fold.
std::vector<std::vector<std::size_t>> foldsByCategory(const std::vector<ProtocolScan>& scans,
                                                      const std::vector<std::string>& categories);

struct CrossvalOptions {
  std::string learn_dir;               ///< folder holding learn0.pcd ... learn44.pcd
  std::vector<std::string> methods;    ///< empty = all of protocolMethodNames()
  std::vector<std::string> candidates; ///< auto's candidates; empty = defaultAutoCandidateLabels(grouping)
  int per_category = 0;                ///< > 0: only the first N scans of each category (quick runs)
  bool scenes = false;                 ///< also score on the generated scenes
  std::string scenes_dir;              ///< folder of scene descriptions (scenes/<group>/*.json)
  int scene_scans = 2;                 ///< virtual-Kinect scans per scene
  int jobs = 0;                        ///< scans segmented in parallel (0 = all cores)
  bool grouping = true;                ///< train grouping models per fold (when built in)
  std::string grouping_backend;        ///< classifier backend of those models ("" = its default)
};

struct FoldResult {
  std::string category;
  std::size_t scans = 0;
  ScanScore mean;
  std::string choice;
};

struct MethodResult {
  std::string method;
  std::vector<FoldResult> folds;
  ScanScore mean;             ///< over every scan of every fold
  bool has_scenes = false;
  double scenes_f = 0;        ///< mean over scenes of the mean over each scene's scans
  std::string scenes_choice;  ///< what the fit on all learn chose
  std::vector<double> scenes_scan_f;  ///< overlap F per generated scan, in CrossvalReport::generated order
};

struct CrossvalReport {
  std::vector<MethodResult> methods;
  std::size_t learn_scans = 0, scene_count = 0, scene_scans = 0;
  double oracle_f = 0;  ///< per scan the best of auto's candidates (no method: for reference)
  double seconds = 0;
  /// Per learn scan: auto's candidates' true F and features (context of the held-out fold), and
  /// the same in every grouping-model context the scan was computed in ("contexts": {"context":
  /// category bitmask of the model's training categories, "candidate_f", "features"}), for
  /// analysing choosers outside RASOR under the protocol; in the JSON report as "scans".
  nlohmann::json scans = nlohmann::json::array();
  /// The same per generated scan (with --scenes; context: the model of all learn), as "generated_scans".
  nlohmann::json generated = nlohmann::json::array();
  nlohmann::json toJson() const;
  std::string table() const;
};

/// Loads the learn scans (IoError naming the folder or a missing learn file), computes the
/// protocol data and runs every method. `chooser_out` (optional) receives auto's chooser fitted
/// on all learn scans, ready to save as the shipped file.
CrossvalReport runCrossval(const CrossvalOptions& options, ProgressSink* progress = nullptr,
                           std::string chooser_out = "");

}  // namespace rasor
