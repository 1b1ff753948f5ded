#pragma once
/// The Segmenter interface and the registry of algorithms by name.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/params/schema.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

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

/// All algorithms RASOR ships, by name.
class SegmenterRegistry {
 public:
  /// The process-wide registry (algorithms are registered explicitly in registry.cpp, because a
  /// static library drops self-registering objects nobody references).
  static const SegmenterRegistry& instance();
  std::vector<std::string> names() const;
  /// Throws AlgorithmError listing the known names.
  const Segmenter& get(const std::string& name) const;
  const Segmenter* find(const std::string& name) const;

 private:
  SegmenterRegistry();
  std::vector<std::unique_ptr<Segmenter>> algorithms_;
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
