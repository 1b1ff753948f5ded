#include "core/experiments/sweep.h"

#include <omp.h>

#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>

#include "core/common/atomic_file.h"
#include "core/io/scan_check.h"
#include "core/common/error.h"
#include "core/segmentation/lookup.h"
#include "core/common/timer.h"
#include "core/experiments/scores.h"
#include "core/experiments/store.h"
#include "core/experiments/sweep_work.h"

namespace rasor {

namespace fs = std::filesystem;

double SweepProgress::etaSeconds() const {
  const std::size_t remaining = total - skipped - done;
  if (remaining == 0) return 0;
  const double r = rate();
  return r > 0 ? remaining / r : -1;
}

namespace detail {

namespace {

/// The cache a worker thread installs while it segments the scan of `slot`.
class SlotCache : public PreprocessCache {
 public:
  SlotCache(ScanSlot& slot, SweepCounters& counters) : slot_(slot), counters_(counters) {}
  std::shared_ptr<const Preprocessed> lookup(const Cloud& input, const PreprocessParams& params) override {
    if (!slot_.scan || &input != slot_.scan->cloud.get()) return nullptr;
    // Computed under the lock: the other workers on this scan need the same result anyway.
    std::lock_guard<std::mutex> lock(slot_.mutex);
    for (const auto& [p, pre] : slot_.preprocessed)
      if (samePreprocessing(p, params)) {
        ++counters_.shared;
        return pre;
      }
    auto pre = std::make_shared<const Preprocessed>(preprocessUncached(input, params));
    slot_.preprocessed.emplace_back(params, pre);
    ++counters_.computed;
    return pre;
  }

 private:
  ScanSlot& slot_;
  SweepCounters& counters_;
};

}  // namespace

void writeFileOnce(const std::string& path, const std::string& text) {
  {
    std::ifstream in(path);
    if (in) {
      const std::string have((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (have == text) return;
    }
  }
  writeFileAtomic(path, text);
}

SweepJob prepareSweep(const ExperimentDefinition& def) {
  SweepJob job;
  job.segmenter = &segmenterNamedIn(def.algorithm, def.source);
  job.sets = expandGrid(def);
  job.scenes = resolveScenes(def);
  for (const auto& spec : def.scores) {
    job.scores.push_back(makeScore(spec, def.source));
    job.score_names.push_back(job.scores.back()->name());
  }
  for (std::size_t i = 0; i < job.scenes.size(); ++i) {
    const auto& s = job.scenes[i];
    job.stored_scenes.push_back({s.name, s.group, s.scene.path});
    for (std::size_t k = 0; k < s.scans; ++k) {
      const std::string source = s.scene.description ? s.scene.path + "#" + std::to_string(k) : s.scene.scanPath(k);
      job.stored_scans.push_back({i, k, source});
      auto slot = std::make_unique<ScanSlot>();
      slot->scene = &s;
      slot->index = k;
      job.slots.push_back(std::move(slot));
    }
  }
  // Every scan file is checked before any runner creates the results folder: a sweep that
  // cannot run leaves nothing behind (scene descriptions were validated when parsed).
  for (const auto& st : job.stored_scans) {
    if (job.scenes[st.scene].scene.description) continue;
    try {
      checkScanFile(st.source);
    } catch (const IoError& e) {
      throw IoError(def.source, "scenes", e.what());
    } catch (const Error& e) {
      throw FormatError(def.source, "scenes", e.what());
    }
  }
  return job;
}

ExperimentResult runExperiment(SweepJob& job, std::size_t set, std::size_t scan, SweepCounters& counters) {
  ScanSlot& slot = *job.slots[scan];
  std::shared_ptr<const Scan> loaded;
  std::shared_ptr<const ScanTruth> truth;
  {
    std::lock_guard<std::mutex> lock(slot.mutex);
    if (!slot.scan) {
      Stopwatch sw;
      slot.scan = std::make_shared<const Scan>(slot.scene->scene.scan(slot.index));
      slot.truth = std::make_shared<const ScanTruth>(ScanTruth::of(*slot.scan));
      counters.load_us += static_cast<long long>(sw.ms() * 1000.0);
    }
    loaded = slot.scan;
    truth = slot.truth;
  }
  ExperimentResult r;
  r.set = set;
  r.scan = scan;
  try {
    SlotCache cache(slot, counters);
    ScopedPreprocessCache use(&cache);
    const Segmentation seg = job.segmenter->segment(*loaded, job.sets[set]);
    r.segments = static_cast<int>(seg.segments.size());
    r.objects = static_cast<int>(seg.objectCount());
    r.total_ms = seg.totalMs();
    r.timings = seg.timings;
    const ScoreInput in(slot.scene->scene, *loaded, seg, truth.get());
    for (const auto& s : job.scores) r.scores.push_back(s->compute(in));
  } catch (const CancelledError&) {
    throw;
  } catch (const Error& e) {
    // One bad experiment is recorded, not fatal: the rest of the grid still tells something.
    r.error = e.what();
    r.scores.assign(job.scores.size(), NAN);
  }
  return r;
}

void finishExperiment(ScanSlot& slot) {
  std::lock_guard<std::mutex> lock(slot.mutex);
  if (slot.remaining > 0 && --slot.remaining == 0) {
    slot.scan.reset();
    slot.truth.reset();
    slot.preprocessed.clear();
  }
}

}  // namespace detail

SweepSummary runSweep(const ExperimentDefinition& def, const SweepOptions& options,
                      const std::function<void(const SweepProgress&)>& on_progress, const std::atomic<bool>* cancel) {
  using namespace detail;
  if (options.out_dir.empty()) throw Error(def.source, "out", "no output folder given");
  SweepJob job = prepareSweep(def);
  auto& slots = job.slots;
  const auto& sets = job.sets;

  const int jobs = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto store = ResultStore::openForSweep(options.out_dir, def.canonical(), def.raw, def.algorithm, def.name, sets,
                                         job.stored_scenes, job.stored_scans, job.score_names, jobs);
  writeFileOnce((fs::path(options.out_dir) / "definition.json").string(), def.raw.dump(2) + "\n");
  writeFileOnce((fs::path(options.out_dir) / "version.txt").string(), std::string("rasor ") + RASOR_VERSION + "\n");

  // Scan-major work list of the experiments not yet in the store.
  const auto finished = store->finished();
  struct Work {
    std::size_t set, scan;
  };
  std::vector<Work> work;
  for (std::size_t c = 0; c < slots.size(); ++c)
    for (std::size_t s = 0; s < sets.size(); ++s)
      if (!finished.count({s, c})) {
        work.push_back({s, c});
        ++slots[c]->remaining;
      }
  if (options.limit > 0 && work.size() > options.limit) work.resize(options.limit);

  SweepSummary summary;
  summary.sets = sets.size();
  summary.scenes = job.scenes.size();
  summary.scans = slots.size();
  SweepProgress progress;
  progress.total = sets.size() * slots.size();
  progress.skipped = finished.size();

  std::atomic<std::size_t> next{0};
  SweepCounters counters;
  std::atomic<bool> stop{false};
  std::mutex progress_mutex, error_mutex;
  std::exception_ptr fatal;
  Stopwatch clock;

  auto worker = [&] {
    // One experiment per thread: nested OpenMP regions inside a segmenter would oversubscribe.
    omp_set_num_threads(1);
    while (!stop.load()) {
      if (cancel && cancel->load()) {
        stop = true;
        break;
      }
      const std::size_t w = next.fetch_add(1);
      if (w >= work.size()) break;
      const Work item = work[w];
      try {
        const ExperimentResult r = runExperiment(job, item.set, item.scan, counters);
        store->add(r);
        finishExperiment(*slots[item.scan]);
        std::lock_guard<std::mutex> lock(progress_mutex);
        ++progress.done;
        if (!r.error.empty()) ++progress.failed;
        progress.elapsed_s = clock.ms() / 1000.0;
        if (on_progress) on_progress(progress);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!fatal) fatal = std::current_exception();
        stop = true;
      }
    }
  };

  std::vector<std::thread> threads;
  const int n_threads = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, work.size()))));
  for (int t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (fatal) std::rethrow_exception(fatal);

  progress.elapsed_s = clock.ms() / 1000.0;
  summary.progress = progress;
  summary.load_ms = counters.load_us.load() / 1000.0;
  summary.preprocess_computed = counters.computed.load();
  summary.preprocess_shared = counters.shared.load();
  summary.cancelled = cancel && cancel->load() && progress.done + progress.skipped < progress.total;
  return summary;
}

}  // namespace rasor
