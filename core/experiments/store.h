#pragma once
/// The results store of a sweep: one SQLite database (`results.sqlite`) in the output folder.
/// Every finished experiment is committed in its own transaction (WAL journal), so killing the
/// runner loses only the experiments in flight, and a rerun reads which (set, scan) pairs are done.
///
/// Tables: meta(key, value) with the canonical definition, the definition as written, the
/// algorithm and the software version; sets(id, name, params JSON); scenes(id, name, grp, path);
/// scans(id, scene_id, scan_index, source); scores(id, name); runs(id, started, version, jobs);
/// results(set_id, scan_id, run_id, segments, objects, total_ms, timings JSON, error) and
/// result_scores(set_id, scan_id, score_id, value). SQL users can join them directly.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/params/schema.h"
#include "core/segmentation/segmentation.h"

struct sqlite3;

namespace rasor {

/// One finished experiment: a parameter set on one scan.
struct ExperimentResult {
  std::size_t set = 0, scan = 0;  ///< indices into StoredSweep::sets / scans
  std::vector<double> scores;     ///< in StoredSweep::score_names order (NaN when it failed)
  int segments = 0;               ///< all segments (objects and background)
  int objects = 0;                ///< object candidates
  double total_ms = 0;            ///< segmentation wall time
  std::vector<StageTiming> timings;
  std::string error;              ///< non-empty when the segmenter or a score threw
  long long run = 0;              ///< run (invocation) that produced it
};

struct StoredScene {
  std::string name, group, path;
};
struct StoredScan {
  std::size_t scene = 0;       ///< index into StoredSweep::scenes
  std::size_t scan_index = 0;  ///< index of the scan within its scene
  std::string source;          ///< file (or scene description) it came from
};

/// Everything a results folder holds, as loaded for the analysis.
struct StoredSweep {
  std::string folder, algorithm, name, version;
  nlohmann::json definition;  ///< as written by the user
  std::vector<ParameterSet> sets;
  std::vector<StoredScene> scenes;
  std::vector<StoredScan> scans;
  std::vector<std::string> score_names;
  std::vector<ExperimentResult> results;  ///< ordered by set, then scan
  std::size_t runs = 0;
};

class ResultStore {
 public:
  /// File name of the database inside the output folder.
  static constexpr const char* kFileName = "results.sqlite";

  /// Opens the store in `folder` for a sweep, creating folder and store if needed. An existing
  /// store must hold the same canonical definition and scan list; otherwise Error naming the
  /// folder (a different experiment already lives there). Starts a new run.
  static std::unique_ptr<ResultStore> openForSweep(const std::string& folder, const nlohmann::json& canonical,
                                                   const nlohmann::json& raw_definition, const std::string& algorithm,
                                                   const std::string& name, const std::vector<ParameterSet>& sets,
                                                   const std::vector<StoredScene>& scenes,
                                                   const std::vector<StoredScan>& scans,
                                                   const std::vector<std::string>& score_names, int jobs);
  /// Reads a finished or partial store; IoError / FormatError naming the folder.
  static StoredSweep load(const std::string& folder);

  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

  /// (set, scan) pairs already in the store.
  std::set<std::pair<std::size_t, std::size_t>> finished() const;
  /// Commits one result in its own transaction; thread-safe. Throws Error when the pair exists.
  void add(const ExperimentResult& r);
  long long run() const { return run_; }

 private:
  ResultStore() = default;
  sqlite3* db_ = nullptr;
  std::string path_;
  long long run_ = 0;
  std::size_t score_count_ = 0;
  mutable std::mutex mutex_;
};

}  // namespace rasor
