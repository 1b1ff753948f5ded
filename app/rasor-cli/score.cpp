// rasor-cli score: the thesis' recognition-based segmentation score. Either one segmented scan
// (--labels) or every scan of one or more scenes segmented with --algorithm; per-scan score files
// (one line per scan, as the thesis' score files) and the per-scene mean.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/rasor-cli/commands.h"
#include "core/common/input_file.h"
#include "core/segmentation/lookup.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/io/scene.h"
#include "core/recognition/recognizer.h"
#include "core/scoring/evaluate.h"
#include "core/segmentation/segmenter.h"

namespace rasor::cli {

std::vector<std::string> splitNames(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void addScoreCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "Recognition-based segmentation score of scans against the scene annotation");
  static std::string model_path, labels_path, algorithm, params_file, out_dir, annotation;
  static std::vector<std::string> inputs, sets;
  static std::size_t scan_index = 0;
  static int scans = 0;
  static RecognitionParams params;
  static bool as_json = false;
  cmd->add_option("-m,--model", model_path, "Model file written by `rasor-cli train`")->required();
  cmd->add_option("-i,--input", inputs, "Scenes (folder, scene.json, description) or scans")->required();
  cmd->add_option("-l,--labels", labels_path, "Segmentation of one scan (PCD from `rasor-cli segment`) instead of --algorithm");
  cmd->add_option("--scan", scan_index, "Scan index for --labels");
  cmd->add_option("-a,--algorithm", algorithm, "Segment every scan with this algorithm, then recognise and score");
  cmd->add_option("-p,--params", params_file, "Parameter-set JSON for --algorithm")->check(CLI::ExistingFile);
  cmd->add_option("-s,--set", sets, "Override one parameter: key=value (repeatable)");
  cmd->add_option("--scans", scans, "Scans per scene (0 = all recorded scans, 1 for descriptions)")->check(CLI::Range(0, 100000));
  cmd->add_option("--annotation", annotation, "Object names left to right, comma separated (overrides the scene's)");
  cmd->add_option("-o,--out", out_dir, "Folder for per-scan score files <scene>.<algorithm>.score");
  addRecognitionOptions(cmd, params);
  cmd->add_flag("--json", as_json, "Print JSON");
  cmd->callback([] {
    if (labels_path.empty() == algorithm.empty()) throw ParameterError("score", "--labels/--algorithm", "give exactly one of them");
    if (!labels_path.empty() && inputs.size() != 1) throw ParameterError("score", "--input", "--labels scores exactly one scan");
    requireRegularFile(model_path);  // a FIFO would block the model reader
    const VfhModel model = VfhModel::load(model_path);
    ParameterSet pset;
    const Segmenter* seg = nullptr;
    if (!algorithm.empty()) {
      pset = buildParameterSet(algorithm, params_file, sets);
      seg = &segmenterNamedIn(algorithm, "--algorithm");
    }
    nlohmann::json report = nlohmann::json::array();
    for (const auto& in : inputs) {
      const Scene scene = openScene(in, scans > 0 ? scans : 1);
      const std::vector<std::string> ann = annotation.empty() ? scene.annotation : splitNames(annotation);
      if (ann.empty()) throw FormatError(in, "annotation", "the scene has no annotation; give --annotation");
      std::vector<std::size_t> which;
      if (!labels_path.empty())
        which = {scan_index};
      else
        for (std::size_t i = 0; i < scene.scanCount() && (scans <= 0 || i < std::size_t(scans)); ++i) which.push_back(i);
      nlohmann::json per_scan = nlohmann::json::array();
      double sum = 0;
      std::string lines;
      for (std::size_t i : which) {
        const Scan scan = scene.scan(i);
        std::vector<std::uint32_t> labels;
        if (seg) {
          labels = seg->segment(scan, pset).labels;
        } else {
          labels = loadPredictionField(labels_path, "label");
          if (labels.size() != scan.size())
            throw FormatError(labels_path, "label", std::to_string(labels.size()) + " points, but the scan has " + std::to_string(scan.size()));
        }
        const auto rec = recognizeLabels(*scan.cloud, labels, model, params);
        const AnnotationScore s = scoreRecognitions(ann, rec);
        sum += s.score;
        nlohmann::json names = nlohmann::json::array();
        for (const auto& r : rec) names.push_back(r.known ? nlohmann::json(r.name) : nlohmann::json(nullptr));
        nlohmann::json js = toJson(s);
        js["scan"] = i;
        js["recognised"] = names;
        per_scan.push_back(js);
        char line[96];
        std::snprintf(line, sizeof line, "%zu\t%.6f\t%d\t%d\n", i, s.score, s.matched, s.annotated);
        lines += line;
      }
      const double mean = which.empty() ? 0.0 : sum / double(which.size());
      const std::string name = scene.name.empty() ? std::filesystem::path(in).stem().string() : scene.name;
      std::string score_file;
      if (!out_dir.empty()) {
        std::filesystem::create_directories(out_dir);
        score_file = (std::filesystem::path(out_dir) / (name + "." + (algorithm.empty() ? "labels" : algorithm) + ".score")).string();
        writeFileAtomic(score_file, "# scan\tscore\tmatched\tannotated  (scene " + name + ", model " + model_path + ")\n" + lines);
      }
      report.push_back({{"scene", name}, {"input", in}, {"annotation", ann}, {"mean", mean}, {"scans", per_scan}, {"score_file", score_file}});
      if (!as_json) std::printf("%s: mean score %.3f over %zu scans (max %zu)%s%s\n", name.c_str(), mean, which.size(), ann.size(),
                                score_file.empty() ? "" : " -> ", score_file.c_str());
    }
    if (as_json) std::cout << report.dump(2) << "\n";
  });
}

}  // namespace rasor::cli
