#pragma once
/// `rasor-cli bench --scaling`: how each algorithm's cost grows with its input. One scene of the
/// virtual Kinect is rendered at several image sizes (the sensor's intrinsics scaled with the
/// image, so every size sees the same view), and at 640x480 with several voxel sizes; every
/// algorithm runs on each setting through the benchmark of bench.h (same process, same clouds).
/// Per algorithm and stage, the exponent b of time ~ size^b is fitted by least squares on the
/// log-log points: over the valid input points for the image sizes, over the voxels of the
/// preprocessed cloud for the voxel sizes (RASOR's algorithms only: the PCL baselines have their
/// own fixed grids) (the voxel grid caps the points every stage after
/// preprocessing sees, so image size alone says little about those stages). b = 1 is linear;
/// n log n over a decade of sizes reads as about 1.1.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/experiments/bench.h"

namespace rasor {

struct ScalingOptions {
  std::string scene;                    ///< scene description file (.json) for the virtual Kinect
  std::vector<std::string> algorithms;  ///< as BenchOptions::algorithms (empty = every algorithm)
  int repeat = 3;                       ///< runs per scan and setting
  int scans = 2;                        ///< scans of the scene per setting (sensor noise and jitter differ)
  std::vector<int> widths{160, 320, 640, 1280};  ///< image widths (4:3)
  std::vector<double> leaves{0.02, 0.01, 0.005};  ///< voxel sizes (m) at 640x480; empty = none
  std::uint32_t seed = 1;                        ///< render seed
};

/// One algorithm on one setting.
struct ScalingPoint {
  std::string setting;   ///< "320x240" or "leaf 0.005 m"
  double points = 0;     ///< valid input points, mean over the scans
  double voxels = 0;     ///< voxels after the preprocessing of this setting, mean over the scans
  double median_ms = 0;  ///< as AlgorithmBench::median_ms
  double peak_mb = 0;    ///< as AlgorithmBench::peak_mb
  std::vector<StageStats> stages;
};

/// One algorithm along one axis, with the fitted exponents.
struct ScalingSeries {
  std::string algorithm;
  std::string axis;  ///< "pixels" (size = valid points) or "leaf" (size = voxels)
  std::vector<ScalingPoint> points;
  double exponent = 0;  ///< of the whole run
  std::vector<std::pair<std::string, double>> stage_exponents;  ///< stages present at every setting
};

struct ScalingReport {
  std::string scene;
  int repeat = 1, scans = 1;
  std::vector<ScalingSeries> series;
};

/// Least-squares slope of log(y) over log(x), over the pairs with x, y > 0; 0 with fewer than two.
double fittedExponent(const std::vector<double>& x, const std::vector<double>& y);

/// Renders and measures (see above). IoError / FormatError for a bad scene file, ParameterError
/// for an image width below 16 or a voxel size outside leaf_size's range, AlgorithmError for an
/// unknown algorithm; progress per setting, cancellable.
ScalingReport runScaling(const ScalingOptions& options, ProgressSink* progress = nullptr);

/// One row per algorithm and setting (size, ms, peak MB), then the exponents per algorithm and
/// stage for each axis.
std::string formatScalingTable(const ScalingReport& report);

nlohmann::json toJson(const ScalingReport& report);

}  // namespace rasor
