#include "core/selection/recursive.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace {

struct Piece {
  std::vector<int> indices;
  Recognition recognition;
};

class Recursion {
 public:
  Recursion(const Scan& scan, const std::vector<ParameterSet>& stages, const VfhModel& model, const RecursionOptions& o,
            ProgressSink* progress)
      : scan_(scan), stages_(stages), model_(model), o_(o), progress_(progress) {}

  /// Final pieces of one candidate at `depth`; appends to `out`, returns how many are known.
  int refine(std::vector<int> indices, int depth, std::vector<Piece>& out) {
    checkCancel(progress_);
    Piece self;
    self.indices = std::move(indices);
    self.recognition = recognise(self.indices);
    if (self.recognition.known || depth >= o_.max_depth || static_cast<int>(self.indices.size()) < o_.min_points) {
      const int known = self.recognition.known;
      out.push_back(std::move(self));
      return known;
    }
    ++result_attempts;
    const ParameterSet& stage = stages_[std::min<std::size_t>(depth + 1, stages_.size() - 1)];
    const Segmentation seg = SegmenterRegistry::instance().get(stage.algorithm()).segment(subScan(self.indices), stage, progress_);
    std::vector<std::vector<int>> children;
    for (const auto& s : seg.segments)
      if (s.isObject() && !s.indices.empty()) children.push_back(s.indices);
    // No progress: the stage returns the candidate whole (or nothing of it).
    if (children.size() < 2) {
      out.push_back(std::move(self));
      return 0;
    }
    std::vector<Piece> below;
    int known = 0;
    for (auto& c : children) known += refine(std::move(c), depth + 1, below);
    if (known == 0) {  // the split recognised nothing: keep the candidate whole
      out.push_back(std::move(self));
      return 0;
    }
    ++result_splits;
    for (auto& p : below) out.push_back(std::move(p));
    return known;
  }

  int result_attempts = 0, result_splits = 0;

 private:
  Recognition recognise(const std::vector<int>& indices) {
    if (indices.empty()) return {};
    std::vector<std::uint32_t> labels(scan_.size(), 0);
    for (int i : indices) labels[i] = 1;
    auto r = recognizeLabels(*scan_.cloud, labels, model_, o_.recognition, nullptr, &cache);
    return r.empty() ? Recognition{} : r.front();
  }

  /// The scan with every point outside `indices` invalid: organization, up and sensor stay, so
  /// segment indices refer to the same pixels.
  Scan subScan(const std::vector<int>& indices) const {
    Scan s = scan_;
    s.cloud.reset(new Cloud(*scan_.cloud));
    std::vector<char> keep(s.cloud->size(), 0);
    for (int i : indices) keep[i] = 1;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < s.cloud->size(); ++i)
      if (!keep[i]) s.cloud->points[i].x = s.cloud->points[i].y = s.cloud->points[i].z = nan;
    s.cloud->is_dense = false;
    s.gt_labels.clear();
    return s;
  }

  const Scan& scan_;
  const std::vector<ParameterSet>& stages_;
  const VfhModel& model_;
  const RecursionOptions& o_;
  ProgressSink* progress_;

 public:
  /// Recognitions by point set: the final labelling looks its candidates up instead of describing
  /// them again.
  RecognitionCache cache;
};

}  // namespace

RecursiveSegmentation segmentRecursively(const Scan& scan, const std::vector<ParameterSet>& stages, const VfhModel& model,
                                         const RecursionOptions& options, ProgressSink* progress) {
  if (stages.empty()) throw ParameterError("recursive segmentation", "stages", "needs at least one parameter set");
  RecursiveSegmentation out;
  const Segmentation first = SegmenterRegistry::instance().get(stages.front().algorithm()).segment(scan, stages.front(), progress);
  Recursion rec(scan, stages, model, options, progress);
  std::vector<Piece> pieces;
  Segmentation& seg = out.segmentation;
  seg.width = first.width;
  seg.height = first.height;
  seg.timings = first.timings;
  seg.diagnostics = first.diagnostics;
  for (const auto& s : first.segments) {
    if (s.isObject())
      rec.refine(s.indices, 0, pieces);
    else
      seg.segments.push_back(s);
  }
  for (auto& p : pieces) seg.segments.push_back({std::move(p.indices), SegmentKind::Object});
  seg.finalizeLabels(scan.size());
  out.attempts = rec.result_attempts;
  out.splits = rec.result_splits;
  // Through the final labels for their ids and the left-to-right order (cached: no second descriptor).
  out.recognitions = recognizeSegmentation(scan, seg, model, options.recognition, progress, &rec.cache);
  return out;
}

}  // namespace rasor
