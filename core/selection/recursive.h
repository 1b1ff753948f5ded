#pragma once
/// Recursive segmentation of segments (the thesis' proposal for scenes whose parts live at
/// different scales, chapter 1 and 5): a coarse stage segments the scene; every object candidate
/// that recognition does not know is segmented again, on its own points, by the next stage; the
/// pieces are recognised and refined the same way. A split is kept only when it pays off: at least
/// one piece below it is recognised. Recursion stops at known objects, at candidates smaller than
/// `min_points`, at `max_depth`, and when a stage does not split a candidate (no progress).
/// Then the opposite, for what a stage cut too finely (a coffee machine's jug and base apart
/// from its body): two touching candidates, not both known, are joined when their union is
/// recognised, as the object a known part already was and matching it no worse; the best
/// such join first, until none is left.
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/recognition/recognizer.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// The largest refinement depth and smallest-candidate size that `rasor-cli segment`, the window's
/// command line and its Refine box accept: deeper recursion never paid off on a Kinect scan (a
/// split needs a recognised piece), and a sensor frame has far fewer than 10^7 points.
inline constexpr int kMaxRecursionDepth = 20;
inline constexpr int kMaxRecursionMinPoints = 10000000;

struct RecursionOptions {
  int max_depth = 3;      ///< levels below the scene; 0 = the first stage only
  int min_points = 200;   ///< candidates with fewer input points are not split again
  bool join = true;       ///< join touching candidates whose union is recognised (see above)
  RecognitionParams recognition;
};

struct RecursiveSegmentation {
  /// Background segments of the first stage plus the final object candidates.
  Segmentation segmentation;
  /// Recognitions of the final object candidates, left to right.
  std::vector<Recognition> recognitions;
  int attempts = 0;  ///< candidates segmented again
  int splits = 0;    ///< of those, splits kept
  int joins = 0;     ///< pairs of touching candidates joined because their union is recognised
};

/// Segments `scan` with `stages[0]`, then refines unknown candidates at depth d with
/// `stages[min(d, size - 1)]` (parameter sets name their algorithm). Throws ParameterError for no
/// stages, AlgorithmError for an unknown algorithm.
RecursiveSegmentation segmentRecursively(const Scan& scan, const std::vector<ParameterSet>& stages, const VfhModel& model,
                                         const RecursionOptions& options = {}, ProgressSink* progress = nullptr);

}  // namespace rasor
