#include "core/selection/recursive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/common/error.h"
#include "core/geometry/clustering.h"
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

  /// Joins touching pieces whose union is recognised (recursive.h), best union first (lowest
  /// descriptor distance); returns how many joins were made.
  int join(std::vector<Piece>& pieces) {
    int joins = 0;
    while (pieces.size() >= 2) {
      checkCancel(progress_);
      // Touching: points of two pieces within kJoinReach, on every third point of each (a
      // candidate's boundary is many points long).
      std::vector<int> owner(scan_.size(), -1), sample;
      for (std::size_t p = 0; p < pieces.size(); ++p)
        for (std::size_t k = 0; k < pieces[p].indices.size(); k += 3) {
          owner[pieces[p].indices[k]] = static_cast<int>(p);
          sample.push_back(pieces[p].indices[k]);
        }
      const RadiusGrid grid(*scan_.cloud, sample, kJoinReach);
      std::set<std::pair<int, int>> touching;
      for (int i : sample)
        grid.forNeighbours(i, [&](int j) {
          if (owner[j] != owner[i]) touching.emplace(std::min(owner[i], owner[j]), std::max(owner[i], owner[j]));
        });
      int best_a = -1, best_b = -1;
      Recognition best;
      std::vector<int> best_union;
      for (const auto& [a, b] : touching) {
        const Recognition& ra = pieces[a].recognition;
        const Recognition& rb = pieces[b].recognition;
        if (ra.known && rb.known) continue;
        std::vector<int> u = pieces[a].indices;
        u.insert(u.end(), pieces[b].indices.begin(), pieces[b].indices.end());
        std::sort(u.begin(), u.end());
        Recognition r = recognise(u);
        if (!r.known) continue;
        // A known part stays what it was, and the union must describe it no worse.
        bool keeps = true;
        for (const Recognition* part : {&ra, &rb})
          if (part->known && (part->name != r.name || r.error > part->error)) keeps = false;
        if (keeps && (best_a < 0 || r.error < best.error)) {
          best_a = a, best_b = b, best = std::move(r), best_union = std::move(u);
        }
      }
      if (best_a < 0) break;
      pieces[best_a].indices = std::move(best_union);
      pieces[best_a].recognition = std::move(best);
      pieces.erase(pieces.begin() + best_b);
      ++joins;
    }
    return joins;
  }

  int result_attempts = 0, result_splits = 0;

 private:
  /// How close (m) two candidates' points come for the candidates to touch: a gap of one or two
  /// Kinect pixels at a metre, not the width of an occluder.
  static constexpr float kJoinReach = 0.015f;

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
  if (options.join) out.joins = rec.join(pieces);
  for (auto& p : pieces) seg.segments.push_back({std::move(p.indices), SegmentKind::Object});
  seg.finalizeLabels(scan.size());
  out.attempts = rec.result_attempts;
  out.splits = rec.result_splits;
  // Through the final labels for their ids and the left-to-right order (cached: no second descriptor).
  out.recognitions = recognizeSegmentation(scan, seg, model, options.recognition, progress, &rec.cache);
  return out;
}

}  // namespace rasor
