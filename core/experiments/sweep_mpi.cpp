// The MPI sweep runner (see sweep.h). Rank 0 dispatches batches and is the only writer of the
// store; workers compute. Messages are small JSON documents: a batch is {"scan", "sets"}, a
// reply the finished results of the previous batch (an empty array asks for the first one).
#include "core/experiments/sweep.h"

#include "core/common/error.h"

#ifdef RASOR_HAVE_MPI

#include <mpi.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/common/hash.h"
#include "core/common/json.h"
#include "core/common/timer.h"
#include "core/experiments/sweep_work.h"

namespace rasor {

namespace {

namespace fs = std::filesystem;
using detail::SweepCounters;
using detail::SweepJob;

enum Tag : int { kTagResults = 1, kTagWork = 2, kTagStop = 3, kTagFailed = 4 };

/// MPI_Init / MPI_Finalize around the run, also when it throws.
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
  ~MpiSession() { MPI_Finalize(); }
  int rank = 0, size = 1;
};

void sendText(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receiveText(const MPI_Status& status) {
  int n = 0;
  MPI_Get_count(&status, MPI_CHAR, &n);
  std::string text(static_cast<std::size_t>(n), '\0');
  MPI_Recv(text.data(), n, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

/// Scores may be NaN (failed experiment), which JSON cannot hold: they travel as their bits.
nlohmann::json toJson(const ExperimentResult& r) {
  nlohmann::json scores = nlohmann::json::array();
  for (double v : r.scores) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    scores.push_back(bits);
  }
  nlohmann::json timings = nlohmann::json::array();
  for (const auto& t : r.timings) timings.push_back({t.stage, t.ms});
  return {{"set", r.set}, {"scan", r.scan}, {"scores", scores}, {"segments", r.segments}, {"objects", r.objects},
          {"total_ms", r.total_ms}, {"timings", timings}, {"error", r.error}};
}

ExperimentResult fromJson(const nlohmann::json& j) {
  ExperimentResult r;
  r.set = j.at("set").get<std::size_t>();
  r.scan = j.at("scan").get<std::size_t>();
  for (const auto& b : j.at("scores")) {
    const std::uint64_t bits = b.get<std::uint64_t>();
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    r.scores.push_back(v);
  }
  r.segments = j.at("segments").get<int>();
  r.objects = j.at("objects").get<int>();
  r.total_ms = j.at("total_ms").get<double>();
  for (const auto& t : j.at("timings")) r.timings.push_back({t.at(0).get<std::string>(), t.at(1).get<double>()});
  r.error = j.at("error").get<std::string>();
  return r;
}

/// A fingerprint of what a rank resolved, so every rank is known to run the same experiments.
std::uint64_t fingerprint(const SweepJob& job) {
  std::string s = std::to_string(job.sets.size()) + "|";
  for (const auto& scan : job.stored_scans) s += scan.source + "|";
  for (const auto& n : job.score_names) s += n + "|";
  return fnv1a(s.data(), s.size());
}

/// True on every rank when `ok` holds on every rank.
bool allRanks(bool ok) {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
}

/// A batch: some sets on one scan.
struct Batch {
  std::size_t scan = 0;
  std::vector<std::size_t> sets;
};

void runWorker(SweepJob& job, const std::atomic<bool>* cancel) {
  omp_set_num_threads(1);
  SweepCounters counters;
  std::size_t held = SIZE_MAX;  // scan whose data this worker keeps between batches
  nlohmann::json done = nlohmann::json::array();
  for (;;) {
    sendText(done.dump(), 0, kTagResults);
    done = nlohmann::json::array();
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    const std::string text = receiveText(status);
    if (status.MPI_TAG == kTagStop) return;
    const auto j = parseJson(text, "MPI batch");
    const std::size_t scan = j.at("scan").get<std::size_t>();
    if (held != scan && held != SIZE_MAX) {
      auto& old = *job.slots[held];
      old.scan.reset();
      old.truth.reset();
      old.preprocessed.clear();
    }
    held = scan;
    try {
      for (const auto& s : j.at("sets")) {
        if (cancel && cancel->load()) break;  // rank 0 re-issues nothing: the rerun does
        done.push_back(toJson(detail::runExperiment(job, s.get<std::size_t>(), scan, counters)));
      }
    } catch (const std::exception& e) {
      sendText(e.what(), 0, kTagFailed);
      MPI_Status st;
      MPI_Probe(0, kTagStop, MPI_COMM_WORLD, &st);
      receiveText(st);
      return;
    }
  }
}

SweepSummary runCoordinator(const ExperimentDefinition& def, const SweepOptions& options, SweepJob& job,
                            ResultStore& store, int ranks,
                            const std::function<void(const SweepProgress&)>& on_progress,
                            const std::atomic<bool>* cancel) {
  const int workers = ranks - 1;
  const auto finished = store.finished();
  // Batches grouped by scan; a scan's sets are cut into pieces only as far as needed to keep
  // every worker busy, since each piece on another worker loads and preprocesses the scan again.
  std::size_t todo = 0;
  std::vector<std::vector<std::size_t>> per_scan(job.slots.size());
  for (std::size_t c = 0; c < job.slots.size(); ++c)
    for (std::size_t s = 0; s < job.sets.size(); ++s)
      if (!finished.count({s, c}) && (options.limit == 0 || todo < options.limit)) {
        per_scan[c].push_back(s);
        ++todo;
      }
  const std::size_t piece = std::max<std::size_t>(1, (todo + 4 * workers - 1) / (4 * workers));
  std::map<std::size_t, std::deque<Batch>> pending;  // scan -> its batches
  for (std::size_t c = 0; c < per_scan.size(); ++c)
    for (std::size_t i = 0; i < per_scan[c].size(); i += piece) {
      Batch b;
      b.scan = c;
      b.sets.assign(per_scan[c].begin() + i, per_scan[c].begin() + std::min(per_scan[c].size(), i + piece));
      pending[c].push_back(std::move(b));
    }

  SweepSummary summary;
  summary.sets = job.sets.size();
  summary.scenes = job.scenes.size();
  summary.scans = job.slots.size();
  summary.ranks = ranks;
  SweepProgress progress;
  progress.total = job.sets.size() * job.slots.size();
  progress.skipped = finished.size();
  std::vector<std::size_t> last_scan(static_cast<std::size_t>(ranks), SIZE_MAX);
  std::string failure;
  int active = workers;
  double own_ms = 0;
  Stopwatch clock;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      // Waiting without spinning: rank 0 shares its core with a worker.
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    Stopwatch own;
    const int from = status.MPI_SOURCE;
    const std::string text = receiveText(status);
    if (status.MPI_TAG == kTagFailed) {
      if (failure.empty()) failure = text;
    } else {
      for (const auto& r : parseJson(text, "MPI results")) {
        const ExperimentResult result = fromJson(r);
        store.add(result);
        ++progress.done;
        if (!result.error.empty()) ++progress.failed;
      }
    }
    progress.elapsed_s = clock.ms() / 1000.0;
    const bool stop = !failure.empty() || (cancel && cancel->load()) || pending.empty();
    if (stop) {
      sendText("", from, kTagStop);
      --active;
    } else {
      // Prefer the scan this worker already holds, else the scan nobody holds yet (in order).
      auto it = pending.find(last_scan[from]);
      if (it == pending.end()) it = pending.begin();
      Batch b = std::move(it->second.front());
      it->second.pop_front();
      if (it->second.empty()) pending.erase(it);
      last_scan[from] = b.scan;
      sendText(nlohmann::json{{"scan", b.scan}, {"sets", b.sets}}.dump(), from, kTagWork);
    }
    own_ms += own.ms();
    if (on_progress && status.MPI_TAG == kTagResults && text != "[]") on_progress(progress);
  }
  if (!failure.empty()) throw Error(options.out_dir, "", "a worker rank failed: " + failure);
  progress.elapsed_s = clock.ms() / 1000.0;
  summary.progress = progress;
  summary.rank0_ms_per_experiment = progress.done ? own_ms / progress.done : 0;
  summary.cancelled = cancel && cancel->load() && progress.done + progress.skipped < progress.total;
  (void)def;
  return summary;
}

}  // namespace

bool sweepMpiAvailable() { return true; }

SweepSummary runSweepMpi(const ExperimentDefinition& def, const SweepOptions& options,
                         const std::function<void(const SweepProgress&)>& on_progress, const std::atomic<bool>* cancel) {
  MpiSession mpi;
  if (mpi.size < 2)
    throw Error(def.source, "", "an MPI sweep needs at least 2 ranks (rank 0 stores, the others compute): "
                                "start it with mpirun -np N, N >= 2");
  if (options.out_dir.empty()) throw Error(def.source, "out", "no output folder given");
  // Every rank resolves the definition itself (shared file system); a fingerprint proves they agree.
  std::string error;
  SweepJob job;
  try {
    job = detail::prepareSweep(def);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!allRanks(error.empty())) throw Error(def.source, "", error.empty() ? "another rank could not resolve the sweep" : error);
  unsigned long long mine = fingerprint(job), root = mine;
  MPI_Bcast(&root, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  if (!allRanks(mine == root))
    throw Error(def.source, "", "the ranks resolved different scans or sets (is every file visible to every rank?)");

  std::unique_ptr<ResultStore> store;
  if (mpi.rank == 0) {
    try {
      store = ResultStore::openForSweep(options.out_dir, def.canonical(), def.raw, def.algorithm, def.name, job.sets,
                                        job.stored_scenes, job.stored_scans, job.score_names, mpi.size - 1);
      detail::writeFileOnce((fs::path(options.out_dir) / "definition.json").string(), def.raw.dump(2) + "\n");
      detail::writeFileOnce((fs::path(options.out_dir) / "version.txt").string(), std::string("rasor ") + RASOR_VERSION + "\n");
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  int ok = error.empty() ? 1 : 0;
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) {
    if (mpi.rank == 0) throw Error(options.out_dir, "", error);
    throw Error(options.out_dir, "", "rank 0 could not open the results store");
  }
  if (mpi.rank != 0) {
    runWorker(job, cancel);
    SweepSummary s;
    s.worker_rank = true;
    s.ranks = mpi.size;
    return s;
  }
  return runCoordinator(def, options, job, *store, mpi.size, on_progress, cancel);
}

}  // namespace rasor

#else  // no MPI in this build

namespace rasor {

bool sweepMpiAvailable() { return false; }

SweepSummary runSweepMpi(const ExperimentDefinition& def, const SweepOptions&,
                         const std::function<void(const SweepProgress&)>&, const std::atomic<bool>*) {
  throw Error(def.source, "", "this rasor-cli was built without MPI (install libopenmpi-dev and rebuild)");
}

}  // namespace rasor

#endif
