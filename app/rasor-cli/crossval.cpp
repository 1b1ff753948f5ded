// rasor-cli crossval: the leave-one-category-out protocol on the mOSD learn scans (and, with
// --scenes, the generated scenes as a second domain). The logic lives in
// core/selection/crossval.h; this file parses options, reports progress and prints.
#include <iostream>
#include <mutex>

#include "app/rasor-cli/commands.h"
#include "core/common/atomic_file.h"
#include "core/selection/crossval.h"

namespace rasor::cli {

namespace {

/// One stderr line per finished scan (and per phase).
class StderrProgress : public ProgressSink {
 public:
  void report(double fraction, const std::string& stage) override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::cerr << "crossval: [" << static_cast<int>(fraction * 100 + 0.5) << "%] " << stage << "\n";
  }

 private:
  std::mutex mutex_;
};

}  // namespace

void addCrossvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("crossval",
                                 "Leave-one-category-out protocol on mOSD learn: every method fitted on three "
                                 "categories, scored on the fourth; --scenes adds the generated scenes");
  static CrossvalOptions opt;
  static std::string methods, candidates, out, chooser_out;
  static bool as_json = false;
  cmd->add_option("--input", opt.learn_dir, "Folder of the mOSD learn scans (learn0.pcd ... learn44.pcd)")->required();
  cmd->add_option("--methods", methods, "Comma-separated methods (default: every algorithm, auto, auto-scene, auto-single; "
                  "auto-scene:CLASSIFIER runs the scene chooser with another scene classifier, e.g. auto-scene:svm)");
  cmd->add_option("--candidates", candidates,
                  "auto's candidates: algorithm names (defaults) or set names of resources/parameter-sets");
  cmd->add_option("--per-category", opt.per_category, "Only the first N scans of each category (quick runs; 0 = all)")
      ->capture_default_str();
  cmd->add_flag("--scenes", opt.scenes, "Also score on the generated scenes (methods fitted on all learn scans)");
  cmd->add_option("--scenes-dir", opt.scenes_dir, "Folder of scene descriptions (default: the source tree's scenes/)");
  cmd->add_option("--scene-scans", opt.scene_scans, "Virtual-Kinect scans per scene")->capture_default_str();
  cmd->add_option("--jobs", opt.jobs, "Scans segmented in parallel (0 = all cores)")->capture_default_str();
  cmd->add_option("--out", out, "Also write the JSON report to this file");
  cmd->add_option("--write-chooser", chooser_out, "Write auto's chooser fitted on all learn scans to this file");
  cmd->add_flag("--json", as_json, "Print JSON instead of the table");
  static bool no_grouping = false;
  cmd->add_flag("--no-grouping", no_grouping,
                "Train no grouping models (no grouping method, no agreement feature; the scene and single choosers do not use them)");
  cmd->callback([] {
    opt.grouping = !no_grouping;
    opt.methods = splitNames(methods);
    opt.candidates = splitNames(candidates);
    StderrProgress progress;
    const CrossvalReport report = runCrossval(opt, &progress, chooser_out);
    if (!out.empty()) writeFileAtomic(out, report.toJson().dump(2) + "\n");
    if (as_json)
      std::cout << report.toJson().dump(2) << "\n";
    else
      std::cout << report.table();
  });
}

}  // namespace rasor::cli
