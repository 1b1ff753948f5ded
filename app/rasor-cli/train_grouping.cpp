// rasor-cli train-grouping --scans FILES/DIRS --out MODEL: trains the pair classifier of the
// `grouping` algorithm on labelled scans and writes a versioned, hash-checked model file.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/grouping/grouping.h"
#include "core/scoring/evaluate.h"
#include "core/segmentation/segmenter.h"

namespace rasor::cli {

namespace {
struct StderrProgress : ProgressSink {
  void report(double fraction, const std::string& stage) override {
    std::cerr << "\rtrain-grouping: " << int(fraction * 100) << "% " << stage << "          " << std::flush;
  }
};

/// Files as given, folders as their .pcd/.ply files in name order (natural order: learn2 < learn10).
std::vector<std::string> expandScans(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) {
    if (std::filesystem::is_directory(item)) {
      std::vector<std::string> files;
      for (const auto& e : std::filesystem::directory_iterator(item)) {
        const auto ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) files.push_back(e.path().string());
      }
      auto key = [](const std::string& p) {
        const std::string stem = std::filesystem::path(p).stem().string();
        std::size_t d = stem.size();
        while (d > 0 && std::isdigit(static_cast<unsigned char>(stem[d - 1]))) --d;
        const long num = d < stem.size() ? std::stol(stem.substr(d)) : -1;
        return std::make_pair(stem.substr(0, d), num);
      };
      std::sort(files.begin(), files.end(), [&](const std::string& a, const std::string& b) { return key(a) < key(b); });
      if (files.empty()) throw IoError(item, "", "folder holds no .pcd or .ply scans");
      out.insert(out.end(), files.begin(), files.end());
    } else if (std::filesystem::is_regular_file(item)) {
      out.push_back(item);
    } else {
      throw IoError(item, "", "no such file or folder");
    }
  }
  return out;
}
}  // namespace

void addTrainGroupingCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("train-grouping", "Train the pair classifier of the `grouping` algorithm on labelled scans");
  static std::vector<std::string> scans, exclude, assignments;
  static std::string out, params_file;
  static grouping::TrainOptions opt;
  cmd->add_option("--scans", scans, "Labelled scans or folders of them (mOSD learn)")->required();
  cmd->add_option("-o,--out", out, "Model file to write (.rgm)")->required();
  cmd->add_option("--backend", opt.backend, "Classifier: rtrees, boost, svm, logreg or xgboost")
      ->check(CLI::IsMember(grouping::classifierBackends()))
      ->capture_default_str();
  cmd->add_option("--exclude-category", exclude,
                  "Leave out mOSD learn scans of these categories (boxes, stacked, occluded, cylindric)")
      ->check(CLI::IsMember({"boxes", "stacked", "occluded", "cylindric"}))
      ->delimiter(',');
  cmd->add_option("--seed", opt.seed, "Classifier seed")->capture_default_str();
  cmd->add_option("--params", params_file, "Over-segmentation parameters (a `grouping` parameter set)");
  cmd->add_option("--set", assignments, "Override a parameter: key=value (repeatable)");
  cmd->callback([] {
    Stopwatch sw;
    std::vector<std::string> files;
    for (const auto& f : expandScans(scans))
      if (std::find(exclude.begin(), exclude.end(), mosdCategory(std::filesystem::path(f).stem().string())) == exclude.end()) files.push_back(f);
    if (files.empty()) throw IoError("", "--scans", "no scans left to train on");
    if (!params_file.empty() || !assignments.empty()) opt.params = buildParameterSet("grouping", params_file, assignments);
    StderrProgress progress;
    const grouping::Model m = grouping::trainFiles(files, opt, &progress);
    std::cerr << "\n";
    grouping::save(m, out);
    std::cout << out << ": " << m.description() << "; " << int(sw.ms()) << " ms\n";
  });
}

}  // namespace rasor::cli
