#pragma once
/// Internals shared by the thread runner (sweep.cpp) and the MPI runner (sweep_mpi.cpp): the
/// resolved sweep, the per-scan slots with their shared preprocessing, and one experiment.
/// Not part of the public API.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/experiments/definition.h"
#include "core/experiments/scores.h"
#include "core/experiments/store.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"

namespace rasor::detail {

/// One scan of the sweep: loaded on first use, shared by every experiment on it, freed after the
/// last one; holds the preprocessing results per distinct preprocessing parameters.
struct ScanSlot {
  const SweepScene* scene = nullptr;
  std::size_t index = 0;  ///< scan index within the scene
  std::mutex mutex;
  std::shared_ptr<const Scan> scan;
  std::shared_ptr<const ScanTruth> truth;
  std::size_t remaining = 0;  ///< experiments still to run on it
  std::vector<std::pair<PreprocessParams, std::shared_ptr<const Preprocessed>>> preprocessed;
};

/// Counters of the shared work, updated from every worker.
struct SweepCounters {
  std::atomic<std::size_t> computed{0}, shared{0};
  std::atomic<long long> load_us{0};
};

/// Everything resolved from a definition; identical on every MPI rank for the same files.
struct SweepJob {
  const Segmenter* segmenter = nullptr;
  std::vector<ParameterSet> sets;
  std::vector<SweepScene> scenes;
  std::vector<std::unique_ptr<SweepScore>> scores;
  std::vector<std::string> score_names;
  std::vector<StoredScene> stored_scenes;
  std::vector<StoredScan> stored_scans;
  std::vector<std::unique_ptr<ScanSlot>> slots;  ///< one per scan, in stored_scans order
};

/// Validates and resolves a definition (algorithm, grid, scenes, scores); throws Error.
SweepJob prepareSweep(const ExperimentDefinition& def);

/// Runs set `set` on scan `scan`, loading the scan on first use and sharing its preprocessing.
/// A segmenter or score error is recorded in the result; CancelledError and load errors throw.
ExperimentResult runExperiment(SweepJob& job, std::size_t set, std::size_t scan, SweepCounters& counters);

/// Drops the scan and its preprocessing once `remaining` experiments on it reach zero.
void finishExperiment(ScanSlot& slot);

/// Writes `text` to `path` unless it exists with that content (temporary file + rename).
void writeFileOnce(const std::string& path, const std::string& text);

}  // namespace rasor::detail
