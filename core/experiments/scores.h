#pragma once
/// The scores a sweep records per experiment, behind one small interface so new scores (the
/// recognition-based score S of thesis chapter 3) plug in without touching the runner, the store
/// or the analysis. A score maps one segmentation of one scan to a number, larger = better.
///
/// Adding a score: implement SweepScore, and add one line to the table in scores.cpp
/// (`{"name", "description", factory}`). Options from the definition's score object (e.g.
/// {"name": "recognition", "model": "MODEL.vfh", "k": 20, "size_tolerance": 0.35}; model relative
/// to the definition file, k and size_tolerance as RecognitionParams) reach the factory, which should load models once
/// there; compute() is called concurrently from the worker threads and must be thread-safe.
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/io/scan.h"
#include "core/io/scene.h"
#include "core/recognition/recognizer.h"
#include "core/scoring/metrics.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// What every experiment on one scan shares: computed once per scan, not per experiment.
struct ScanTruth {
  std::vector<std::uint32_t> objects;  ///< Scan::groundTruthObjects() (empty without ground truth)
  std::vector<std::uint8_t> valid;     ///< 1 where the point is finite
  /// Recognitions of this scan's segments, shared by every experiment on it (recognition score).
  std::shared_ptr<RecognitionCache> recognitions = std::make_shared<RecognitionCache>();
  /// Fills objects and valid from a scan.
  static ScanTruth of(const Scan& scan);
};

/// Everything a score may look at, with lazily computed, shared intermediate results.
class ScoreInput {
 public:
  /// `truth` (optional) is the scan's precomputed ground truth; computed on demand when null.
  ScoreInput(const Scene& scene, const Scan& scan, const Segmentation& segmentation, const ScanTruth* truth = nullptr)
      : scene(scene), scan(scan), segmentation(segmentation), truth_(truth) {}
  const Scene& scene;
  const Scan& scan;
  const Segmentation& segmentation;
  /// Ground-truth metrics of the object candidates (computed once however many scores use them).
  /// Throws FormatError naming the scan when it has no ground truth.
  const SegmentationMetrics& groundTruthMetrics() const;
  /// The scan's shared recognition cache; null without precomputed ScanTruth.
  RecognitionCache* recognitionCache() const { return truth_ ? truth_->recognitions.get() : nullptr; }

 private:
  const ScanTruth* truth_;
  mutable std::optional<SegmentationMetrics> gt_;
};

class SweepScore {
 public:
  virtual ~SweepScore() = default;
  /// Column name in the store and the analysis ("overlap_f").
  virtual std::string name() const = 0;
  /// Axis label with unit for charts ("overlap F (0-1)").
  virtual std::string label() const = 0;
  /// Larger is better. Thread-safe.
  virtual double compute(const ScoreInput& input) const = 0;
};

/// Creates a score from its spec: a name, or an object with "name" and options. Throws
/// ParameterError naming `source` and listing the known names for an unknown score.
std::unique_ptr<SweepScore> makeScore(const nlohmann::json& spec, const std::string& source);
/// Known score names, in listing order.
std::vector<std::string> scoreNames();
/// Axis label of a score name (the name itself when unknown).
std::string scoreLabel(const std::string& name);

}  // namespace rasor
