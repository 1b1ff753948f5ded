#pragma once
/// Learned grouping of surface patches into objects (after Richtsfeld et al. 2012, "Segmentation
/// of unknown objects in indoor environments"): a scan is over-segmented into small smooth
/// patches (patches.h), every pair of patches that touch or that only an occluder / a depth
/// shadow separates gets a relation feature vector, a classifier (classifier.h) turns it into
/// P(same object), and a greedy correlation clustering joins patches while the evidence for
/// joining is positive. The classifier, the feature scaling and the feature definitions travel in
/// one versioned, hash-checked model file.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/grouping/classifier.h"
#include "core/grouping/patches.h"
#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/segmentation/furniture_panels.h"
#include "core/segmentation/object_limits.h"
#include "core/segmentation/segmentation.h"

namespace rasor::grouping {

struct TrainOptions;
struct PairSetRef {
  const FeatureMatrix* x;
  const std::vector<int>* y;
  int scans;
};

/// A trained, validated grouping model (cheap to copy; the classifier is shared and read-only).
class Model {
 public:
  /// Backend that made it ("rtrees", "boost", "svm", "logreg", "xgboost").
  const std::string& backend() const { return backend_; }
  /// Free text: what it was trained on (scans, seed, options), stored in the file.
  const std::string& description() const { return description_; }
  /// P(same object) for raw (unstandardised) feature rows in featureNames() order.
  std::vector<double> probabilities(const FeatureMatrix& raw) const;
  /// The model file's bytes (what save() writes).
  std::string serialize() const;
  /// Parses and validates model file bytes; FormatError naming `source` for anything wrong.
  static Model deserialize(const std::string& bytes, const std::string& source);
  bool valid() const { return classifier_ != nullptr; }

 private:
  friend Model fitModel(const PairSetRef&, const TrainOptions&, ProgressSink*);
  std::string backend_, description_;
  std::vector<double> mean_, scale_;  ///< standardisation: (x - mean) * scale
  std::shared_ptr<const PairClassifier> classifier_;
};

/// Magic and format version of model files (layout in model.cpp).
constexpr char kModelMagic[8] = {'R', 'A', 'S', 'O', 'R', 'G', 'R', 'P'};
constexpr std::uint32_t kModelVersion = 1;

/// Reads a model file; IoError when it cannot be read, one FormatError naming the file when it
/// is truncated, of another version or feature set, or fails its FNV-1a checksum.
Model loadModel(const std::string& path);
/// Writes a model atomically (temporary file + rename); IoError naming the path.
void save(const Model& model, const std::string& path);
/// Path of the shipped default model: resourceRoot()/resources/models/grouping-default.rgm (installed data or the source tree; RASOR_HOME overrides).
std::string defaultModelPath();
/// The shipped default model (trained on all 45 mOSD learn scans, `make grouping-model`),
/// loaded once per process; throws as loadModel when it is missing or damaged.
const Model& defaultModel();

struct TrainOptions {
  std::string backend = "xgboost";
  std::uint64_t seed = 1;
  /// Over-segmentation parameters (a set of the `grouping` schema); empty = schema defaults.
  ParameterSet params;
  /// Patches whose ground-truth majority covers less than this fraction are left out of training.
  double min_purity = 0.5;
};

/// Trains on scans with ground truth (others are skipped; AlgorithmError when none has any or
/// only one kind of pair occurs). Same scans, options and seed -> byte-identical serialize().
Model train(const std::vector<Scan>& labelled_scans, const TrainOptions& options, ProgressSink* progress = nullptr);
/// The same from scan files, loading one at a time (IoError / FormatError naming a bad file).
Model trainFiles(const std::vector<std::string>& paths, const TrainOptions& options, ProgressSink* progress = nullptr);
/// Fits a model to labelled pair rows (raw features); what train() and trainFiles() end with.
Model fitModel(const PairSetRef& pairs, const TrainOptions& options, ProgressSink* progress);



/// The grouping step's own parameters (after the patches), declared once in groupingBinding().
struct GroupingParams {
  double stop_probability;  ///< joining stops when the weighted evidence P(same) - this is not positive
  double resplit_stop;      ///< oversized groups are contracted again with this stop (off at or below stop_probability)
  int min_object_size;      ///< smaller groups join a neighbour or are dropped (voxels)
  ObjectLimits limits;      ///< larger or longer groups are background (core/segmentation/object_limits.h)
  double support_fraction;  ///< fraction of voxels near a support plane that makes a group support
  double cylinder_rms;      ///< round walls whose joint footprint circle fits within this join (m; 0 = off)
  double cylinder_up_cos;   ///< a wall's mean |normal . up| is at most this
  double cylinder_max_radius;  ///< largest footprint circle radius (m)
  double cylinder_overlap;  ///< the two walls' height ranges overlap by this fraction of the shorter
  double cylinder_floor;    ///< a flat group at support height this much inside the circle is the floor
  PanelRule panels;         ///< furniture panels are background (core/segmentation/furniture_panels.h)
  double fixture_depth;     ///< handles and switches: 90 % of the voxels this close in front of a wall-like support (m; 0 = off)
  int nested_support_min_size;  ///< up-facing patches at one height inside an oversized group are support from this size (voxels; 0 = off)
  double support_band;          ///< object points within this many RMS of a support's points from its plane are support (0 = off)
  double bump_angle;            ///< a candidate meeting the supports with voxel normals within this mean angle is a bump of them (deg; 0 = off)
};
const ParameterBinding<GroupingParams>& groupingBinding();

/// Parameter schema of the grouping algorithm (preprocessing, patchBinding(), groupingBinding());
/// the `grouping` segmenter declares exactly this.
const ParameterSchema& groupingSchema();

/// Patches, relations and P(same) of one scan: compute once, score many candidate segmentations.
struct Evidence {
  PatchGraph graph;
  std::vector<double> probability;  ///< per graph.pairs entry
};

/// Segments with an explicit model (cross-validation); `params` is a set of groupingSchema().
/// Object candidates 1..N in `labels`; support and background as the other algorithms. With
/// `evidence`, also hands over the patch graph and probabilities it built (what evidence() gives
/// for the same patch and preprocessing parameters), so that `auto` need not build them twice.
Segmentation segment(const Scan& scan, const ParameterSet& params, const Model& model, ProgressSink* progress = nullptr,
                     Evidence* evidence = nullptr);
/// Whether `params` (a set of groupingSchema()) builds the same patch graph as the schema
/// defaults, i.e. segment()'s evidence equals evidence(scan, model).
bool defaultPatchGraph(const ParameterSet& params);
/// Builds the evidence with the schema defaults (or `params` when given).
Evidence evidence(const Scan& scan, const Model& model, const ParameterSet* params = nullptr);

/// Agreement of ANY segmentation of `scan` with the model, without ground truth: over the
/// touching and occlusion-related patch pairs, weighted by sqrt(contact voxels + occluded lines),
/// the mean of P(same) where the segmentation joins the two patches (same object label, by
/// majority over each patch's points) and 1 - P(same) where it separates them; pairs whose
/// patches both lie outside every object are left out. In [0, 1]; 0.5 when no pair counts.
/// Used by `auto` to rank candidate segmentations.
double agreement(const Evidence& evidence, const Segmentation& segmentation);
double agreement(const Scan& scan, const Segmentation& segmentation, const Model& model);

}  // namespace rasor::grouping
