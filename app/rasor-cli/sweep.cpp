// rasor-cli sweep: runs (or resumes) a parameter sweep from an experiment definition into a
// results folder. The logic lives in core/experiments/sweep.h; this file parses options, handles
// Ctrl-C and prints progress.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/timer.h"
#include "core/experiments/sweep.h"

namespace rasor::cli {

namespace {

std::atomic<bool> g_cancel{false};
void onSignal(int) { g_cancel = true; }

std::string clock(double s) {
  if (s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

}  // namespace

void addSweepCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sweep", "Run every (parameter set, scan) experiment of a definition in parallel into a "
                                          "results folder; rerun to resume");
  static std::string definition, out;
  static int jobs = 0;
  static std::size_t limit = 0;
  static bool quiet = false, mpi = false;
  cmd->add_option("definition", definition, "Experiment definition (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", out, "Results folder (created; an existing one of the same definition is resumed)")->required();
  cmd->add_option("-j,--jobs", jobs, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--limit", limit, "Stop after this many new experiments (0 = all)")->capture_default_str();
  cmd->add_flag("-q,--quiet", quiet, "No progress on stderr");
  cmd->add_flag("--mpi", mpi,
                "Spread the experiments over MPI ranks (run under mpirun -np N, N >= 2): rank 0 owns the store, "
                "the others compute; resumes and is resumed by thread runs");
  cmd->callback([] {
    const ExperimentDefinition def = loadExperimentDefinition(definition);  // validated before anything runs
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const bool tty = isatty(fileno(stderr));
    Stopwatch since;
    auto progress = [&](const SweepProgress& p) {
      const bool last = p.done + p.skipped == p.total;
      if (quiet || (!last && since.ms() < (tty ? 250 : 2000))) return;
      since.lap();
      const std::size_t finished = p.done + p.skipped;
      std::fprintf(stderr, "%ssweep: %zu/%zu (%.0f%%) %.1f exp/s ETA %s%s%s", tty ? "\r" : "", finished, p.total,
                   100.0 * finished / std::max<std::size_t>(1, p.total), p.rate(), clock(p.etaSeconds()).c_str(),
                   p.failed ? (" failed " + std::to_string(p.failed)).c_str() : "", tty && !last ? "   " : "\n");
      std::fflush(stderr);
    };
    SweepOptions options;
    options.out_dir = out;
    options.jobs = jobs;
    options.limit = limit;
    const SweepSummary s = mpi ? runSweepMpi(def, options, progress, &g_cancel) : runSweep(def, options, progress, &g_cancel);
    if (s.worker_rank) return;  // rank 0 reports for the whole run
    if (tty && !quiet) std::fprintf(stderr, "\n");
    std::printf("sweep '%s' (%s): %zu sets x %zu scans of %zu scenes = %zu experiments\n", def.name.c_str(),
                def.algorithm.c_str(), s.sets, s.scans, s.scenes, s.progress.total);
    std::printf("ran %zu experiments (%zu failed), skipped %zu already in %s, in %.1f s: %.1f experiments/s\n",
                s.progress.done, s.progress.failed, s.progress.skipped, out.c_str(), s.progress.elapsed_s, s.progress.rate());
    if (s.ranks > 0)
      std::printf("MPI: %d ranks (%d workers); rank 0 spent %.3f ms per experiment storing and dispatching\n", s.ranks,
                  s.ranks - 1, s.rank0_ms_per_experiment);
    else
      std::printf("scan loading %.0f ms; preprocessing computed %zu times, shared %zu times\n", s.load_ms,
                  s.preprocess_computed, s.preprocess_shared);
    if (s.cancelled) {
      std::printf("interrupted: rerun the same command to resume\n");
      throw CancelledError("sweep interrupted; rerun to resume");
    }
  });
}

}  // namespace rasor::cli
