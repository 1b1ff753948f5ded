#pragma once
/// Recognition of object candidates with a VfhModel (thesis 3.2.1-3.2.3).
///
/// For a segment: VFH descriptor, the k nearest model descriptors under chi-square distance
/// (exact linear scan with early termination; k = 20 as the thesis validated), and for each
/// candidate j the quotient Q_j = phi(e_j; mu_0j, sigma_0j) / phi(e_j; mu, sigma) (eq. 3.8 without
/// the constant prior 1/n_d). The candidate with the largest Q wins; Q < 1 means the match is no
/// more likely than the prior and the segment is "unknown" (3.2.3). The object confidence is
/// eq. 3.5 with p_n = Q_best / sum_j Q_j (eq. 3.3) and n_d_omega the winner's descriptor count.
///
/// Deliberate deviation, both tails of eq. 3.8: the match density is evaluated at max(e, mu_0)
/// and the background density at min(e, mu), i.e. each is held at its peak on the side where a
/// normal density misrepresents it. Taken literally, (a) the quotient falls below 1 again for
/// errors much smaller than mu_0 (the two densities cross on both sides), rejecting matches
/// better than any seen in training, and (b) a descriptor whose own errors are large (a box whose
/// faces turn edge-on between training views) gets an enormous Q for any large error, because
/// the normal background's tail vanishes faster than its own; it then wins against the correct,
/// closer candidate and accepts unknown objects. With both corrections Q never increases with
/// the error, and a match is accepted (Q >= 1) only when its error is typical of its descriptor
/// and not too large: the acceptance band of the thesis' Figure 3.5 on its upper side.
///
/// Second deviation, a size check. VFH without its size component is scale invariant, so an
/// unknown mug matches the coffee pot's descriptor of the same view and an unknown keyboard a
/// flat box: the quotient alone rejected under half of the unknown objects. Each model view
/// stores the principal extents of its training cluster; a candidate whose two largest extents,
/// or their aspect ratio, differ from the segment's by more than the factor 1 + size_tolerance
/// is no match (Q = 0). The aspect term separates a round bowl from a flat box of similar size.
/// Both extents belong to the same partial view, so the check needs no full object model; the
/// cost is that a segment cut short by occlusion or over-segmentation is rejected too, which
/// the segmentation score should punish anyway. size_tolerance = 0 restores the thesis.
///
/// Third deviation, colour evidence (models of format 3; colour.h). VFH and the size check see
/// geometry only, so on real shelves every ordinary box of a model box's size was named after it
/// (28 % of lccp's candidates on the 45 mOSD learn scans, which contain no model object). Each
/// model view stores its cluster's hue / saturation / grey histogram and a colour error model from
/// the same neighbouring views as VFH's (colour_mu0, colour_sigma0); the background is the colour
/// distance between views of different objects. The candidate's colour quotient
/// Q_c = phi(e_c; colour_mu0, colour_sigma0) / phi(e_c; colour_mu, colour_sigma), with the same
/// tail corrections, is a likelihood ratio of its own; under independence the evidence of both
/// multiplies, so a candidate's quotient is Q = Q_shape * Q_c. A candidate whose colour is more
/// likely another object's (Q_c < 1) is no match, and a segment is known only when the winner's
/// shape quotient alone is >= 1 too, so a good colour never carries a rejected shape. The
/// histogram ignores brightness, so the same object under other light, or at another distance,
/// keeps its colour; but a model trained on one sensor's colours expects that sensor (train
/// recorded views for real scans, see README). colour = false (or a model of format 1 / 2)
/// restores the behaviour without colour; with size_tolerance = 0 as well, the thesis.
#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/params/binding.h"
#include "core/recognition/model.h"
#include "core/scoring/annotation_score.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// Recognition options, declared with their specs in recognitionBinding() (the initializers are
/// the defaults of a default-constructed struct; tst_params checks that they agree).
struct RecognitionParams {
  int k = 20;  ///< nearest descriptors considered
  /// Relative size difference at which a candidate stops matching (see the file comment);
  /// 0 switches the size check off.
  float size_tolerance = 0.2f;
  /// Use the colour evidence when the model has it (see the file comment); false switches it off.
  bool colour = true;
};

/// The recognition options as typed parameters (group "recognition"): the CLI's `-k` and
/// `--size-tolerance` are generated from it.
const ParameterBinding<RecognitionParams>& recognitionBinding();

/// Result for one object candidate.
struct Recognition {
  std::uint32_t label = 0;  ///< object candidate id (segmentation label)
  bool known = false;       ///< false: rejected (Q < 1) or no descriptor
  std::string name;         ///< recognised object, "" when unknown
  std::string best_name;    ///< most probable object even when rejected ("" without descriptor)
  double q = 0;             ///< quotient Q of the winning candidate (eq. 3.8)
  double confidence = 0;    ///< p(O) of eq. 3.5 for the winner
  double error = 0;         ///< chi-square distance to the winning descriptor
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< m, sensor frame
  float phi_deg = NAN, theta_deg = NAN;  ///< view angles of the winning descriptor (coarse pose)
  int model_view = -1;      ///< index of the winning descriptor
  int points = 0;           ///< input points of the segment
  int voxels = 0;           ///< voxels that entered the descriptor
  /// sizeDifference() to the winning descriptor's view; NaN when the model has no extents.
  double size_difference = NAN;
  /// Colour distance (colour.h) to the winning descriptor; NaN without colour.
  double colour_difference = NAN;
  double q_shape = 0;       ///< VFH quotient of the winner alone
  double q_colour = NAN;    ///< colour quotient of the winner; NaN without colour
  std::string reason;       ///< why unknown ("too small", "Q < 1", "size mismatch", "colour mismatch")
};

/// One nearest descriptor.
struct Neighbour {
  int view = -1;
  float error = 0;
};

/// Exact k nearest model descriptors of `hist` by chi-square distance, ascending (ties by index).
std::vector<Neighbour> nearestDescriptors(const VfhModel& model, const VfhHistogram& hist, int k);

/// Quotient Q of a match with error e to model view v (see the file comment).
double matchQuotient(const VfhModel& model, int view, double error);

/// Colour quotient Q_c of a colour distance to model view v (see the file comment); the model
/// must have colour.
double colourQuotient(const VfhModel& model, int view, double distance);

/// Size difference of a segment with principal extents `extent` to model view v: the largest
/// of max(s, v) / min(s, v) - 1 over the two largest extents and over their aspect ratio
/// (0 = same size and shape); NaN when the view has no extent.
double sizeDifference(const VfhModel& model, int view, const Eigen::Vector3f& extent);

/// Recognises one descriptor (fills everything but label, centroid, points and voxels).
Recognition recognizeDescriptor(const VfhModel& model, const ClusterDescriptor& d, const RecognitionParams& params);

/// Recognitions of segments of one cloud, keyed by the segment's point set, the model and the
/// parameters. In a sweep most parameter sets cut most objects identically, so the descriptor
/// (the expensive part) is computed once per distinct segment of a scan. Thread-safe; valid for
/// one cloud only (the owner drops it with the scan).
class RecognitionCache {
 public:
  /// The cached recognition of this segment, or false.
  bool find(std::uint64_t key, Recognition& out) const;
  void insert(std::uint64_t key, const Recognition& r);
  std::size_t hits() const;
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::uint64_t, Recognition> map_;
  mutable std::size_t hits_ = 0;
};

/// Recognises every object candidate of a per-point label image (0 = none) over `cloud`, sorted
/// left to right from the sensor's point of view (by x / z of the centroid). Throws
/// ParameterError when labels and cloud differ in size. With a `cache` (for this cloud),
/// segments recognised before are looked up instead of described again.
std::vector<Recognition> recognizeLabels(const Cloud& cloud, const std::vector<std::uint32_t>& labels, const VfhModel& model,
                                         const RecognitionParams& params = {}, ProgressSink* progress = nullptr,
                                         RecognitionCache* cache = nullptr);

/// For the GUI and the score: recognises the object candidates of a segmentation of `scan`.
std::vector<Recognition> recognizeSegmentation(const Scan& scan, const Segmentation& segmentation, const VfhModel& model,
                                               const RecognitionParams& params = {}, ProgressSink* progress = nullptr,
                                               RecognitionCache* cache = nullptr);

/// The accepted recognitions (known = true) as the annotation matcher's input, keeping the
/// left-to-right order of `recognitions`.
std::vector<RecognisedName> recognisedSequence(const std::vector<Recognition>& recognitions);

/// Recognition-based score of one scan: `annotation` (names left to right) against the accepted
/// recognitions (thesis eq. 3.9 with normalised Q, see annotation_score.h).
AnnotationScore scoreRecognitions(const std::vector<std::string>& annotation, const std::vector<Recognition>& recognitions);

/// JSON of one recognition: label, name (null when unknown), best_name, known, q, confidence,
/// error, centroid [m], phi_deg, theta_deg, points, voxels, size_difference, colour_difference,
/// q_shape, q_colour, reason.
nlohmann::json toJson(const Recognition& r);

/// JSON of a scan score: score, annotated, matched, matches [{annotation, recognition, score}].
nlohmann::json toJson(const AnnotationScore& s);

}  // namespace rasor
