#pragma once
/// Ground-truth segmentation metrics, computed as the UOIS / OCID evaluation code does
/// (`multilabel_metrics`, Xie et al.): every ground-truth object is paired with every predicted
/// object candidate, the pairs are matched one-to-one by the Hungarian algorithm maximising the
/// total pair F-measure, and precision / recall are pooled over the matched pairs.
///
/// Inputs are per-pixel object ids: 0 = no object (invalid, support, background), any other
/// value = one object. Ids need not be consecutive. For mOSD ground truth use
/// Scan::groundTruthObjects(); predictions are the `label` field written by `rasor-cli segment`.
///
/// Deliberate differences from the Python reference, all documented at the fields below:
/// - a Hungarian pair with zero overlap is not a match (UOIS's munkres pads the assignment with
///   such pairs arbitrarily; they add no overlap but could add boundary true positives);
/// - boundaries are the object pixels whose 4-neighbour inside the image has another id (UOIS uses
///   DAVIS' seg2bmap, which marks the east / south / south-east transitions half a pixel towards
///   the origin); the image border is not a boundary;
/// - the dilation radius is a fixed 3 px (UOIS computes ceil(0.003 * image diagonal), which is 3
///   for 640 x 480), so tiny test images behave like full scans.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rasor {

/// Radius of the disk (pixels, x^2 + y^2 <= r^2) by which boundaries are dilated before matching.
constexpr int kBoundaryDilationPx = 3;
/// A matched pair counts as a detected object (for percent75) when its F-measure exceeds this.
constexpr double kDetectedPairF = 0.75;
/// Over-/under-segmentation: region A is a "piece" of region B when their overlap holds at least
/// kPieceOwnFraction of A's pixels and at least kPieceMinFraction of B's pixels (the second rule
/// keeps a few stray pixels from counting as a split).
constexpr double kPieceOwnFraction = 0.20;
constexpr double kPieceMinFraction = 0.05;

/// One Hungarian match between a ground-truth object and a predicted candidate.
struct MatchedPair {
  std::uint32_t gt_id = 0, pred_id = 0;  ///< ids as they appear in the input images
  double f = 0;                          ///< pair F-measure (Dice) = 2 |G n P| / (|G| + |P|)
  std::size_t true_positives = 0;        ///< |G n P| in pixels
};

/// Metrics of one scan, or the plain mean over scans (meanMetrics). All values are in [0, 1]
/// except the counts (objects; integers for one scan, means over scans) and VI (nats).
///
/// Edge cases follow UOIS: no GT object and no candidate -> all P/R/F and percent75 are 1;
/// candidates but no GT object -> F 0, precision 0, recall 1, percent75 0; GT objects but no
/// candidate -> F 0, precision 1, recall 0, percent75 0 (boundary values alike).
struct SegmentationMetrics {
  /// Matched true-positive pixels / all candidate pixels, / all GT object pixels; F = harmonic mean
  /// (0 when both are 0).
  double overlap_precision = 0, overlap_recall = 0, overlap_f = 0;
  /// The same with boundary pixels: a matched candidate's boundary pixel is a true positive when a
  /// boundary pixel of its GT object lies within kBoundaryDilationPx (and vice versa for recall);
  /// denominators are all candidate / all GT boundary pixels. 0 for unorganized input.
  double boundary_precision = 0, boundary_recall = 0, boundary_f = 0;
  /// False when the input was unorganized (height 1), so the boundary values are meaningless.
  bool boundary_available = false;
  double percent75 = 0;   ///< detected75 / gt_objects
  double detected75 = 0;  ///< matched pairs with pair F > kDetectedPairF
  double gt_objects = 0, predicted_objects = 0;
  /// GT objects of which at least two candidates are pieces (see kPieceOwnFraction).
  double over_segmented = 0;
  /// GT objects that are a piece of a candidate of which another GT object is a piece too.
  double under_segmented = 0;
  /// Variation of information H(G|P) + H(P|G) in nats between the two label images (each
  /// background taken as one more segment), over the pixels of the `valid` mask passed to
  /// evaluateSegmentation (all pixels when none). 0 = identical partitions.
  double variation_of_information = 0;
  /// The Hungarian matches with positive overlap (empty in means).
  std::vector<MatchedPair> matches;
};

/// Compares per-pixel object ids (0 = none) of ground truth and prediction. Both vectors have
/// width*height entries, row-major; height == 1 means unorganized (no boundary metrics).
/// `valid` (empty, or one entry per pixel, non-zero = use) restricts the variation of information
/// to pixels where the ground truth is defined, e.g. finite points (mOSD label != 0): otherwise
/// the invalid pixels, which both sides trivially agree on, would dilute it.
/// Throws rasor::Error when sizes differ.
SegmentationMetrics evaluateSegmentation(const std::vector<std::uint32_t>& gt, const std::vector<std::uint32_t>& pred,
                                         std::uint32_t width, std::uint32_t height,
                                         const std::vector<std::uint8_t>& valid = {});

/// Plain mean over scans of every numeric field (boundary_available: all scans have it). An
/// empty list gives a default-constructed result.
SegmentationMetrics meanMetrics(const std::vector<SegmentationMetrics>& per_scan);

}  // namespace rasor
