// rasor-cli bench: speed (and, with ground truth, quality) of RASOR's algorithms and the PCL
// baselines on the same clouds in one process. The logic lives in core/experiments/bench.h; this
// file parses options, loads the scans and prints.
#include <chrono>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/recognition/model.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/experiments/bench.h"
#include "core/experiments/scaling.h"

namespace rasor::cli {

namespace {

/// Progress lines on stderr: when the algorithm changes and at most every 2 s otherwise, so a
/// long run shows it is alive without flooding logs.
class StderrProgress : public ProgressSink {
 public:
  void report(double fraction, const std::string& stage) override {
    const std::string algorithm = stage.substr(0, stage.find(' '));
    if (algorithm == last_algorithm_ && since_.ms() < 2000 && fraction < 1.0) return;
    last_algorithm_ = algorithm;
    since_.lap();
    std::cerr << "bench: " << static_cast<int>(fraction * 100 + 0.5) << "% " << stage << "\n";
  }

 private:
  std::string last_algorithm_;
  Stopwatch since_;
};

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Time algorithms and PCL baselines on the same scans (median/min ms, "
                                          "per stage, quality when ground truth exists)");
  static std::string input, params_dir, scaling;
  static std::vector<std::string> algorithms, assignments;
  static std::vector<int> widths;
  static std::vector<double> leaves;
  static int repeat = 3, baseline_limit = 0, scaling_scans = 2;
  static bool as_json = false, quiet = false;
  const ScalingOptions scaling_defaults;
  widths = scaling_defaults.widths;
  leaves = scaling_defaults.leaves;
  cmd->add_option("-i,--input", input, "Scan file (PCD/PLY) or folder of scans");
  cmd->add_option("--scaling", scaling,
                  "Instead of --input: render this scene description with the virtual Kinect at every --widths "
                  "image size and, at 640x480, every --leaves voxel size, and fit how each algorithm's time grows");
  cmd->add_option("--widths", widths, "Image widths for --scaling (4:3)")->delimiter(',')->capture_default_str();
  cmd->add_option("--leaves", leaves, "Voxel sizes (m) for --scaling at 640x480")->delimiter(',')->capture_default_str();
  cmd->add_option("--scaling-scans", scaling_scans, "Scans of the scene per --scaling setting")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--set", assignments, "key=value for every algorithm that has the parameter (repeatable)");
  cmd->add_option("-a,--algorithms", algorithms,
                  "Comma-separated algorithm and baseline names (default: all registered algorithms and "
                  "pcl-euclidean, pcl-rgrgb, pcl-rgrgb-full, pcl-lccp)")
      ->delimiter(',');
  cmd->add_option("-r,--repeat", repeat, "Runs per scan and algorithm")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--params-dir", params_dir, "Folder with <algorithm>.json parameter sets (others use defaults)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--baseline-limit", baseline_limit, "Run the PCL baselines on the first N scans only (0 = all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  static std::string model;
  cmd->add_option("--model", model,
                  "Also recognise every object candidate of each RASOR algorithm's result with this VFH model "
                  "(rasor-cli train; e.g. resources/models/default.vfh) and report segment + recognise, the live pipeline")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", as_json, "Print the full report as JSON");
  cmd->add_flag("-q,--quiet", quiet, "No progress on stderr");
  cmd->callback([] {
    if (input.empty() == scaling.empty()) throw ParameterError("bench", "--input/--scaling", "give exactly one of them");
    if (!scaling.empty()) {
      if (!params_dir.empty() || !assignments.empty() || !model.empty())
        throw ParameterError("bench", "--scaling", "runs every algorithm with its defaults; --params-dir, --set and --model do not apply");
      ScalingOptions so;
      so.scene = scaling;
      so.algorithms = resolveBenchAlgorithms(algorithms);
      so.repeat = repeat;
      so.scans = scaling_scans;
      so.widths = widths;
      so.leaves = leaves;
      StderrProgress progress;
      const ScalingReport report = runScaling(so, quiet ? nullptr : &progress);
      if (as_json)
        std::cout << toJson(report).dump(2) << "\n";
      else
        std::cout << formatScalingTable(report);
      return;
    }
    BenchOptions options;
    options.algorithms = resolveBenchAlgorithms(algorithms);  // unknown names fail before loading
    options.repeat = repeat;
    options.params_dir = params_dir;
    options.baseline_limit = baseline_limit;
    options.assignments = assignments;
    if (!model.empty()) options.model = std::make_shared<const VfhModel>(VfhModel::load(model));  // fails before loading scans
    const auto files = listScanFiles(input);
    Stopwatch load;
    std::vector<Scan> scans;
    std::vector<double> scan_load_ms;
    scans.reserve(files.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (!quiet && files.size() > 1 && (i == 0 || i + 1 == files.size() || i % 10 == 0))
        std::cerr << "bench: loading " << i + 1 << "/" << files.size() << " " << files[i] << "\n";
      Stopwatch one;
      scans.push_back(loadScan(files[i]));
      scan_load_ms.push_back(one.ms());
    }
    const double load_ms = load.ms();
    const IoBench io = measureIo(scans, scan_load_ms);
    StderrProgress progress;
    BenchReport report = runBench(scans, options, quiet ? nullptr : &progress);
    report.load_ms = load_ms;
    report.io = io;
    if (as_json)
      std::cout << toJson(report).dump(2) << "\n";
    else
      std::cout << formatBenchTable(report);
  });
}

}  // namespace rasor::cli
