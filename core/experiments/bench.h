#pragma once
/// The benchmark behind `rasor-cli bench`: every requested algorithm (RASOR's registry and the PCL
/// baselines of baselines.h) runs N times on the same in-memory scans in one process. Reports the
/// median and minimum wall time overall and per stage, the quality against ground truth when the
/// scans have it (UOIS overlap F and %75, core/scoring/metrics.h), per-category means for mOSD
/// learn scans, and the speed ratio of every RASOR algorithm to every baseline on the same scans.
#include <nlohmann/json.hpp>

#include <memory>

#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/scoring/metrics.h"

namespace rasor {

struct VfhModel;

struct BenchOptions {
  /// Registry names and/or baseline names; empty = every registered algorithm, then every baseline.
  std::vector<std::string> algorithms;
  int repeat = 3;  ///< runs per scan and algorithm (>= 1)
  /// Folder with parameter sets named <algorithm>.json; algorithms without one use their defaults.
  std::string params_dir;
  /// Baselines run only on the first N scans (0 = all): pcl-rgrgb-full takes about a second a scan.
  int baseline_limit = 0;
  /// "key=value" assignments (as `--set`), applied after the parameter-set file to every RASOR
  /// algorithm whose schema has the key; ParameterError when no requested algorithm has it.
  std::vector<std::string> assignments;
  /// When set, every RASOR algorithm's result is also recognised with this model (every object
  /// candidate, as the window does with each live frame), timed separately and together with the
  /// segmentation: the live pipeline's cost. Baselines are not recognised.
  std::shared_ptr<const VfhModel> model;
};

/// Median and minimum of one stage (ms). Median over scans of the per-scan median over repeats.
struct StageStats {
  std::string stage;
  double median_ms = 0, min_ms = 0;
};

/// Quality and speed of one algorithm on one mOSD category.
struct CategoryStats {
  std::string category;
  std::size_t scans = 0;
  double overlap_f = 0, percent75 = 0, median_ms = 0;
};

struct AlgorithmBench {
  std::string name;
  bool baseline = false;
  std::string params;  ///< "defaults" or the parameter-set file used
  std::vector<std::string> scans;     ///< scan names it ran on (file stems), in input order
  std::vector<double> scan_median_ms; ///< per scan: median wall time over the repeats
  std::vector<double> scan_min_ms;    ///< per scan: fastest repeat
  double median_ms = 0;  ///< median over scans of scan_median_ms
  double min_ms = 0;     ///< fastest single run
  double mean_ms = 0;    ///< mean of scan_median_ms
  /// Peak resident memory while this algorithm ran, above the resident memory before it (MB;
  /// the scans are already loaded). Covers the whole process life when the kernel does not let
  /// the peak be reset (peak_reset false).
  double peak_mb = 0;
  bool peak_reset = false;
  std::vector<StageStats> stages;  ///< in the order the algorithm reports them
  std::size_t quality_scans = 0;   ///< scans with ground truth
  SegmentationMetrics quality;     ///< plain mean over quality_scans (valid when quality_scans > 0)
  std::vector<SegmentationMetrics> scan_quality;  ///< per scan (empty entries when no ground truth)
  std::vector<CategoryStats> categories;          ///< mOSD categories present, in report order
  /// With BenchOptions::model (else negative): medians over scans of the per-scan medians over
  /// repeats of recognising the result (ms), of segmenting + recognising it (the live pipeline),
  /// and of the object candidates recognised per scan.
  double recognition_median_ms = -1, pipeline_median_ms = -1, candidates_median = 0;
};

/// RASOR algorithm vs baseline: medians over the scans both ran on.
struct BenchRatio {
  std::string algorithm, baseline;
  std::size_t scans = 0;
  double algorithm_ms = 0, baseline_ms = 0;
  double speedup = 0;  ///< baseline_ms / algorithm_ms (> 1: the RASOR algorithm is faster)
};

/// Scan reading and writing per scan, over the bench's own inputs: how long loadScan took for
/// each file (median), and saveLabelledPcd (binary_compressed with the scan's labels, through
/// writeFileAtomic: fsync included) into a temporary file.
struct IoBench {
  std::size_t scans = 0;        ///< scans loaded (and as many saved, at most kIoBenchSaves)
  std::size_t saves = 0;        ///< scans saved
  double load_median_ms = 0;    ///< loadScan, median over the scans
  double save_median_ms = 0;    ///< saveLabelledPcd, median over the saved scans
  std::size_t median_points = 0;  ///< points of a median-sized scan (a 640x480 frame: 307200)
};

/// At most this many scans are saved for IoBench: enough for a stable median, and the bench's
/// inputs may be hundreds of scans.
constexpr std::size_t kIoBenchSaves = 10;

/// Fills IoBench from the per-file load times and the loaded scans (saves into the system's
/// temporary folder, removed again). Throws IoError when the temporary file cannot be written.
IoBench measureIo(const std::vector<Scan>& scans, const std::vector<double>& load_ms);

struct BenchReport {
  std::vector<std::string> inputs;  ///< file paths of the scans
  int repeat = 1;
  int baseline_limit = 0;
  double load_ms = 0;  ///< time spent loading the scans (not part of any measurement)
  IoBench io;          ///< loadScan / saveLabelledPcd per scan
  std::vector<AlgorithmBench> algorithms;
  std::vector<BenchRatio> ratios;
};

/// The .pcd / .ply files of a path: the file itself, or the folder's files (not recursive) in
/// natural order (learn2 before learn10). Throws IoError when the path does not exist or a folder
/// holds no scan.
std::vector<std::string> listScanFiles(const std::string& file_or_dir);

/// Natural name order: digit runs compare by value, so "learn2" < "learn10".
bool naturalLess(const std::string& a, const std::string& b);

/// Checks and expands the algorithm list (empty = all): throws AlgorithmError naming the first
/// unknown name and listing the known ones; duplicates are dropped.
std::vector<std::string> resolveBenchAlgorithms(const std::vector<std::string>& requested);

/// Runs the benchmark on already loaded scans (their `source` names the rows). Parameter sets
/// are loaded before anything runs, so a bad file fails fast. Progress: fraction done and
/// "<algorithm> <scan>" as the stage; cancellation is honoured between runs.
BenchReport runBench(const std::vector<Scan>& scans, const BenchOptions& options, ProgressSink* progress = nullptr);

/// Human-readable report: one row per algorithm (median ms, min ms, F, %75), the speed ratios
/// ("cbs vs pcl-rgrgb: 150x faster"), per-stage medians and per-category means.
std::string formatBenchTable(const BenchReport& report);

nlohmann::json toJson(const BenchReport& report);

}  // namespace rasor
