#pragma once
/// The Segmenter interface and the registry of algorithms by name.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/common/timer.h"
#include "core/io/scan.h"
#include "core/params/binding.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// The interface every algorithm offers. Algorithms derive from AlgorithmSegmenter<Config>
/// (below), which runs the frame every algorithm shares; a segmenter that only delegates (one
/// that chooses another algorithm per scan) may implement segment() directly.
class Segmenter {
 public:
  virtual ~Segmenter() = default;
  /// Registry name, e.g. "euclidean", "cbs", "sci".
  virtual std::string name() const = 0;
  /// One-line description for listings.
  virtual std::string description() const = 0;
  /// Parameters, including the shared preprocessing ones.
  virtual const ParameterSchema& schema() const = 0;
  /// Segments a scan. Labels are returned for every input point. Never throws on empty or all-NaN
  /// input (returns zero segments); throws CancelledError when `progress` asks to stop.
  virtual Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress = nullptr) const = 0;

  /// Default parameter set of this algorithm.
  ParameterSet defaults() const { return ParameterSet(name(), schema()); }
};

/// One segment of the voxel cloud, as the voxel-level step of an algorithm returns it.
struct VoxelSegment {
  std::vector<int> voxels;  ///< indices into the preprocessed (voxel) cloud
  SegmentKind kind = SegmentKind::Object;
};
using VoxelSegments = std::vector<VoxelSegment>;

/// Appends `segments` to `result.segments`, each voxel set expanded to the input points it
/// covers (Preprocessed::expand).
void appendExpanded(const Preprocessed& pre, VoxelSegments&& segments, Segmentation& result);

/// What the voxel-level step of an algorithm works on, and where it reports.
class VoxelFrame {
 public:
  /// `watch` runs since the start of the current stage.
  VoxelFrame(const Scan& scan, const Preprocessed& pre, const PreprocessParams& params, Segmentation& result,
             ProgressSink* progress, Stopwatch watch)
      : scan(scan), pre(pre), preprocess(params), diagnostics(result.diagnostics), result_(result), progress_(progress),
        watch_(watch) {}

  const Scan& scan;                    ///< the input scan (up vector, source); its cloud is not to be segmented
  const Preprocessed& pre;             ///< the shared preprocessing: voxel cloud, input map, derived cache
  const PreprocessParams& preprocess;  ///< the crop box and voxel size that made `pre`
  Diagnostics& diagnostics;            ///< planes, hulls and notes for the view

  /// The voxel cloud (read-only: it may be shared between the runs of a sweep).
  const Cloud& cloud() const { return *pre.cloud; }
  /// Ends a stage: records its wall-clock time under `name`, reports `fraction` (0..1 of the
  /// whole run) and throws CancelledError when the caller asked to stop.
  void stage(const char* name, double fraction) {
    result_.addTiming(name, watch_.lap());
    if (progress_) {
      progress_->report(fraction, name);
      progress_->check();
    }
  }

 private:
  Segmentation& result_;
  ProgressSink* progress_;
  Stopwatch watch_;
};

/// The skeleton every algorithm shares (template method): validates the set's cross-field
/// rules, preprocesses (crop box, voxel grid; shared between the runs of a sweep), times the
/// stages, checks for cancellation, and carries the voxel segments back to every input pixel
/// (labels 1..N for objects, segment ids for all). Subclasses implement only the voxel step.
class VoxelSegmenter : public Segmenter {
 public:
  Segmentation segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress = nullptr) const final;

 protected:
  /// The algorithm proper on the voxel cloud. Returns segments in output order; an empty list
  /// for clouds too small to segment (never throws for them).
  virtual VoxelSegments voxelStep(VoxelFrame& frame, const ParameterSet& params) const = 0;
};

/// A VoxelSegmenter whose parameters are the fields of `Config`, declared once in a
/// ParameterBinding: the schema is the shared preprocessing plus that binding, and the
/// algorithm receives its values typed.
template <typename Config>
class AlgorithmSegmenter : public VoxelSegmenter {
 public:
  explicit AlgorithmSegmenter(ParameterBinding<Config> binding)
      : binding_(std::move(binding)), schema_(binding_.schema(preprocessBinding().schema())) {}
  const ParameterSchema& schema() const final { return schema_; }
  /// The typed values of a set of this algorithm.
  Config config(const ParameterSet& params) const { return binding_.read(params); }

 protected:
  /// The voxel-level step with the typed parameters.
  virtual VoxelSegments segmentVoxels(VoxelFrame& frame, const Config& config) const = 0;

 private:
  VoxelSegments voxelStep(VoxelFrame& frame, const ParameterSet& params) const final {
    return segmentVoxels(frame, binding_.read(params));
  }
  ParameterBinding<Config> binding_;
  ParameterSchema schema_;
};

/// All algorithms RASOR ships, by name.
class SegmenterRegistry {
 public:
  /// The process-wide registry, built on first use: the algorithms of core/segmentation listed
  /// in registry.cpp, then those of the modules above it (SegmenterRegistration) by position.
  static const SegmenterRegistry& instance();
  std::vector<std::string> names() const;
  /// Throws AlgorithmError listing the known names.
  const Segmenter& get(const std::string& name) const;
  const Segmenter* find(const std::string& name) const;

 private:
  SegmenterRegistry();
  std::vector<std::unique_ptr<Segmenter>> algorithms_;
};

/// Registers an algorithm of a module above core/segmentation (grouping, selection), which the
/// registry cannot name without a dependency cycle: one static instance in the algorithm's
/// source. `position` orders these algorithms after the built-in ones (grouping 10, auto 20).
/// A static library drops an object nobody references, so that source also defines an
/// `extern "C"` anchor (rasor_link_NAME) which its module's CMake target declares undefined in
/// every link (rasor_keep_linked in core/CMakeLists.txt).
struct SegmenterRegistration {
  using Factory = std::unique_ptr<Segmenter> (*)();
  SegmenterRegistration(int position, Factory factory);
};

}  // namespace rasor

namespace rasor {

/// True when `path` is a .json file whose top level has "algorithm" and "params" (a parameter set).
bool isParameterSetFile(const std::string& path);
/// Loads a parameter-set file for the algorithm it names, validated against that schema.
ParameterSet loadParameterSetFile(const std::string& path);
/// Builds the parameter set for `algorithm`: defaults, then the file (if any), then k=v assignments.
ParameterSet buildParameterSet(const std::string& algorithm, const std::string& params_file,
                               const std::vector<std::string>& assignments);

}  // namespace rasor
