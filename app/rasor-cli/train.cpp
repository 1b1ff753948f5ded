// rasor-cli train --views DIR... --out MODEL: VFH model with error model from labelled views
// (folders written by `rasor-cli synth-turntable`, or folders of labelled scans).
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/timer.h"
#include "core/recognition/model.h"

namespace rasor::cli {

namespace {
struct StderrProgress : ProgressSink {
  std::string prefix;
  void report(double fraction, const std::string& stage) override {
    std::cerr << "\r" << prefix << stage << " " << int(fraction * 100) << "%   " << std::flush;
  }
};
}  // namespace

void addTrainCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train a VFH recognition model from folders of labelled views");
  static std::vector<std::string> views;
  static std::string out, name;
  static TrainOptions opt;
  cmd->add_option("--views", views, "Folders of training views (one object each; views.json gives name and angles)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--out", out, "Model file to write (.vfh)")->required();
  cmd->add_option("--name", name, "Object name for folders without views.json (default: ground-truth name or folder name)");
  cmd->add_option("--phi-range", opt.phi_range_deg, "Error-model range in phi (deg); 0 = one turntable step")->capture_default_str();
  cmd->add_option("--theta-range", opt.theta_range_deg, "Error-model range in theta (deg); 0 = one elevation step")->capture_default_str();
  cmd->add_option("--leaf", opt.descriptor.leaf, "Voxel edge (m)")->capture_default_str();
  cmd->add_option("--min-relative-sigma", opt.min_relative_sigma, "Lower bound of sigma_0 relative to mu_0")->capture_default_str();
  cmd->add_flag("--size-component", opt.descriptor.size_component, "Fill VFH's size component (absolute size; default off)");
  cmd->callback([] {
    Stopwatch sw;
    std::vector<TrainingView> all;
    StderrProgress progress;
    for (const auto& dir : views) {
      progress.prefix = "train: ";
      auto v = loadTrainingFolder(dir, opt.descriptor, name, &progress);
      all.insert(all.end(), v.begin(), v.end());
    }
    std::cerr << "\n";
    VfhModel m = trainModel(all, opt);
    m.training["folders"] = views;
    m.save(out);
    std::cout << out << ": " << m.size() << " descriptors of " << m.objects.size() << " objects (";
    for (std::size_t i = 0; i < m.objects.size(); ++i) std::cout << (i ? ", " : "") << m.objects[i] << " " << m.countOf(int(i));
    std::cout << "); background mu " << m.mu << " sigma " << m.sigma << "; " << int(sw.ms()) << " ms\n";
  });
}

}  // namespace rasor::cli
