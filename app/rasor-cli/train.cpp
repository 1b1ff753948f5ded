// rasor-cli train --views DIR... --out MODEL: VFH model with error model from labelled views
// (folders written by `rasor-cli synth-turntable`, or folders of labelled scans).
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/timer.h"
#include "core/common/error.h"
#include "core/recognition/default_model.h"
#include "core/recognition/model.h"

namespace rasor::cli {

namespace {
// Progress only on a terminal: a log (or a test) keeps one line per failure.
struct StderrProgress : ProgressSink {
  std::string prefix;
  bool tty = isatty(fileno(stderr));
  void report(double fraction, const std::string& stage) override {
    if (!tty) return;
    std::cerr << "\r" << prefix << stage << " " << int(fraction * 100) << "%   " << std::flush;
  }
};
}  // namespace

void addTrainCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train a VFH recognition model from folders of labelled views");
  static std::vector<std::string> views;
  static std::string out, name;
  static TrainOptions opt;
  static bool default_recipe = false;
  static std::vector<std::string> segments, indices;
  static std::string base;
  cmd->add_option("--views", views, "Folders of training views (one object each; views.json gives name and angles)")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--default", default_recipe,
                "Train the shipped default model from its recipe (five objects on the virtual turntable; `make model`) instead of --views");
  cmd->add_option("--segment", segments, "Recorded scan holding a labelled segment of the object --name (repeatable, with --indices)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--indices", indices, "Point-index file of the segment in the matching --segment scan (whitespace-separated indices)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--base", base, "Start from this model's views (e.g. resources/models/default.vfh) and add the new ones")->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", out, "Model file to write (.vfh)")->required();
  cmd->add_option("--name", name, "Object name for folders without views.json (default: ground-truth name or folder name)");
  cmd->add_option("--phi-range", opt.phi_range_deg, "Error-model range in phi (deg); 0 = one turntable step")->capture_default_str();
  cmd->add_option("--theta-range", opt.theta_range_deg, "Error-model range in theta (deg); 0 = one elevation step")->capture_default_str();
  cmd->add_option("--leaf", opt.descriptor.leaf, "Voxel edge (m)")->capture_default_str();
  cmd->add_option("--min-relative-sigma", opt.min_relative_sigma, "Lower bound of sigma_0 relative to mu_0")->capture_default_str();
  cmd->add_option("--min-colour-sigma", opt.min_colour_sigma, "Lower bound of the colour error model's sigma_0 (colour chi-square units)")
      ->check(CLI::Range(0.0001, 2.0))
      ->capture_default_str();
  cmd->add_flag("--size-component", opt.descriptor.size_component, "Fill VFH's size component (absolute size; default off)");
  cmd->callback([] {
    Stopwatch sw;
    StderrProgress progress;
    if (default_recipe && (!views.empty() || !segments.empty() || !base.empty()))
      throw ParameterError("train", "--default", "trains the recipe alone; drop --views, --segment and --base");
    if (!default_recipe && views.empty() && segments.empty()) throw ParameterError("train", "--views", "give --views, --segment or --default");
    if (segments.size() != indices.size()) throw ParameterError("train", "--indices", "give one --indices file per --segment scan");
    if (!segments.empty() && name.empty()) throw ParameterError("train", "--name", "name the object of the --segment views");
    if (default_recipe) {
      progress.prefix = "train: ";
      const VfhModel m = trainRecipe(defaultModelRecipe(), &progress);
      std::cerr << "\n";
      m.save(out);
      std::cout << out << ": " << m.size() << " descriptors of " << m.objects.size() << " objects, source hash "
                << m.training["source_hash"].get<std::string>() << "; " << int(sw.ms()) << " ms\n";
      return;
    }
    std::vector<TrainingView> all;
    VfhModel base_model;
    if (!base.empty()) {
      base_model = VfhModel::load(base);
      all = trainingViewsOf(base_model, base);
      opt.descriptor = base_model.descriptor;  // new views must be described as the base's were
    }
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const Scan s = loadScan(segments[i]);
      all.push_back(makeSegmentView(s, loadIndexFile(indices[i], s.size()), name, opt.descriptor));
    }
    for (const auto& dir : views) {
      progress.prefix = "train: ";
      auto v = loadTrainingFolder(dir, opt.descriptor, name, &progress);
      all.insert(all.end(), v.begin(), v.end());
    }
    std::cerr << "\n";
    VfhModel m = trainModel(all, opt);
    m.training["folders"] = views;
    if (!segments.empty()) m.training["segments"] = segments;
    if (!base.empty()) m.training["base"] = {{"file", base}, {"training", base_model.training}};
    m.save(out);
    std::cout << out << ": " << m.size() << " descriptors of " << m.objects.size() << " objects (";
    for (std::size_t i = 0; i < m.objects.size(); ++i) std::cout << (i ? ", " : "") << m.objects[i] << " " << m.countOf(int(i));
    std::cout << "); background mu " << m.mu << " sigma " << m.sigma << "; " << int(sw.ms()) << " ms\n";
  });
}

}  // namespace rasor::cli
