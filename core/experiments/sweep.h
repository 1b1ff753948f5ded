#pragma once
/// The sweep runner behind `rasor-cli sweep`: every (parameter set, scan) pair of an experiment
/// definition, in parallel, into the results store of the output folder.
///
/// Shared work: each scan is loaded (or rendered) once, when the first experiment on it starts,
/// and dropped when its last one finishes; the crop + voxel preprocessing is computed once per
/// scan and distinct preprocessing parameters and handed to every segmenter through
/// core/preprocess's PreprocessCache. Work is ordered scan-major so only about `jobs` scans are
/// in memory at once.
#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

#include "core/common/progress.h"
#include "core/experiments/definition.h"

namespace rasor {

struct SweepOptions {
  std::string out_dir;
  int jobs = 0;  ///< worker threads; 0 = all hardware threads
  /// Stop after this many new experiments (0 = no limit); for tests and partial runs.
  std::size_t limit = 0;
};

/// Progress of a running sweep (passed to the callback after every finished experiment).
struct SweepProgress {
  std::size_t total = 0;     ///< experiments of the definition
  std::size_t skipped = 0;   ///< already in the store when this run started
  std::size_t done = 0;      ///< finished in this run
  std::size_t failed = 0;    ///< of `done`, experiments whose segmenter or score threw
  double elapsed_s = 0;      ///< wall time of this run
  double rate() const { return elapsed_s > 0 ? done / elapsed_s : 0; }  ///< experiments/s
  /// Seconds until all remaining experiments are done at the current rate (-1 = unknown).
  double etaSeconds() const;
};

struct SweepSummary {
  SweepProgress progress;
  std::size_t sets = 0, scenes = 0, scans = 0;
  double load_ms = 0;        ///< total time spent loading or rendering scans
  std::size_t preprocess_computed = 0, preprocess_shared = 0;  ///< cache misses / hits
  bool cancelled = false;
  int ranks = 0;                  ///< MPI: processes in the run (0 = thread runner)
  bool worker_rank = false;       ///< MPI: this process was a worker; rank 0 holds the figures
  double rank0_ms_per_experiment = 0;  ///< MPI: rank 0's own time (decode, store, dispatch) per result
};

/// Runs (or resumes) the sweep. Validates and resolves everything, opens the store (Error when the
/// folder holds another experiment), then runs the missing experiments. `on_progress` is called
/// from worker threads, serialised. Cancellation through `cancel` stops after the experiments in
/// flight; what finished is in the store.
SweepSummary runSweep(const ExperimentDefinition& def, const SweepOptions& options,
                      const std::function<void(const SweepProgress&)>& on_progress = {},
                      const std::atomic<bool>* cancel = nullptr);

/// True when this build has MPI (OpenMPI at configure time).
bool sweepMpiAvailable();

/// The same sweep spread over MPI ranks (`mpirun -np N rasor-cli sweep DEF --out DIR --mpi`).
/// Initialises and finalises MPI itself. Rank 0 resolves the work, owns the results store and is
/// its only writer; ranks 1..N-1 are workers that take batches of experiments grouped by scan
/// (a worker keeps its scan and the scan's preprocessing while its batches stay on that scan) and
/// send the results back. Each experiment is computed exactly as by runSweep, so the stored scores
/// are identical bit for bit, and the store is the same: an MPI run resumes a thread run and vice
/// versa. A killed rank takes the whole job down with it (OpenMPI aborts the job); what rank 0
/// had committed stays, and rerunning the command re-issues what was in flight. Needs >= 2 ranks;
/// throws Error when built without MPI.
SweepSummary runSweepMpi(const ExperimentDefinition& def, const SweepOptions& options,
                         const std::function<void(const SweepProgress&)>& on_progress = {},
                         const std::atomic<bool>* cancel = nullptr);

}  // namespace rasor
