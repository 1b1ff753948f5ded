#pragma once
/// `auto`: runs the chooser's candidate segmentations of a scan (auto_chooser.h), in parallel and
/// sharing one preprocessing, scores them without ground truth and returns the chosen one.
///
/// Why it lives in core/selection and not in core/segmentation: it depends on the chooser, the
/// scene description and the candidate algorithms themselves, which sit above the single
/// algorithms; it registers itself with the registry (SegmenterRegistration in
/// auto_segmenter.cpp), so the GUI's algorithm box, `segment -a auto` and sweeps get it like any
/// other algorithm.
#include <memory>
#include <string>
#include <vector>

#include "core/segmentation/segmenter.h"
#include "core/selection/auto_chooser.h"

namespace rasor {

namespace grouping {
class Model;
}

/// The candidate segmentations of one scan, in the chooser's candidate order.
struct CandidateRun {
  std::vector<Segmentation> segmentations;
  std::vector<std::vector<double>> features;  ///< candidateFeatures of them
  double candidates_ms = 0, features_ms = 0;  ///< wall-clock time of both stages
};

/// Candidate sets with the preprocessing keys of `preprocess` (a set whose schema has
/// preprocessSpecs()) copied in, so that all candidates share one crop and voxel grid.
std::vector<ParameterSet> withPreprocessing(const std::vector<ParameterSet>& candidates, const ParameterSet& preprocess);

/// Segments `scan` with every set (OpenMP over candidates, deterministic: each result depends
/// only on its set) through one shared preprocessing cache, and computes the features unless
/// `features` is false. With a grouping `model`, `grouping` sets segment with it (instead of the
/// shipped default model) and the features include every candidate's agreement with it.
CandidateRun runCandidates(const Scan& scan, const std::vector<ParameterSet>& sets, ProgressSink* progress = nullptr,
                           bool features = true, const grouping::Model* model = nullptr);

/// The parameters of `auto` beyond the shared preprocessing, declared once in its binding.
struct AutoConfig {
  std::string chooser;  ///< one of AutoChooser::kinds()
};

/// Delegates to other algorithms (the candidates run their own skeleton), so it implements
/// segment() directly; its parameters are typed like every algorithm's.
class AutoSegmenter : public Segmenter {
 public:
  /// Uses `chooser`, or the shipped one (resources/auto/chooser.json, loaded on first use) when
  /// null; `model` for the grouping candidate and agreement, or the shipped grouping model.
  explicit AutoSegmenter(std::shared_ptr<const AutoChooser> chooser = nullptr,
                         std::shared_ptr<const grouping::Model> model = nullptr);
  std::string name() const override { return "auto"; }
  std::string description() const override;
  const ParameterSchema& schema() const override { return schema_; }
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress = nullptr) const override;

 private:
  const AutoChooser& chooser() const;
  std::shared_ptr<const AutoChooser> chooser_;
  std::shared_ptr<const grouping::Model> model_;
  ParameterBinding<AutoConfig> binding_;
  ParameterSchema schema_;
};

}  // namespace rasor
