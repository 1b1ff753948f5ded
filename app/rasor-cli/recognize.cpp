// rasor-cli recognize --model MODEL --input SCAN --labels LABELS.pcd: names, quotient Q,
// confidence, centroid and coarse pose of every object candidate, left to right.
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/rasor-cli/commands.h"
#include "core/common/input_file.h"
#include "core/common/error.h"
#include "core/common/timer.h"
#include "core/io/scene.h"
#include "app/rasor-cli/bound_options.h"
#include "core/recognition/recognizer.h"
#include "core/scoring/evaluate.h"

namespace rasor::cli {

void addRecognitionOptions(CLI::App* cmd, RecognitionParams& params) {
  addBoundOptions(cmd, recognitionBinding(), params);
  // A switch, not a bound value. CLI11 runs option callbacks in the order the options were
  // added, so this one (added last) runs after the bound ones, which rebuild `params` from
  // the bound fields and would otherwise reset `colour`.
  cmd->add_flag_callback("--no-colour", [&params] { params.colour = false; }, "Ignore the model's colour evidence (shape and size only; with --size-tolerance 0 the thesis)");
}

void addRecognizeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("recognize", "Recognise the object candidates of a segmented scan with a VFH model");
  static std::string model_path, input, labels_path;
  static std::size_t scan_index = 0;
  static RecognitionParams params;
  static bool as_json = false;
  cmd->add_option("-m,--model", model_path, "Model file written by `rasor-cli train`")->required();
  cmd->add_option("-i,--input", input, "Scan (PCD/PLY) or scene")->required();
  cmd->add_option("--scan", scan_index, "Scan index within a scene");
  cmd->add_option("-l,--labels", labels_path, "PCD written by `rasor-cli segment` (field label = object candidates)")->required();
  addRecognitionOptions(cmd, params);
  cmd->add_flag("--json", as_json, "Print JSON");
  cmd->callback([] {
    requireRegularFile(model_path);  // a FIFO would block the model reader
    const VfhModel model = VfhModel::load(model_path);
    const Scene scene = openScene(input);
    const Scan scan = scene.scan(scan_index);
    std::uint32_t w = 0, h = 0;
    const auto labels = loadPredictionField(labels_path, "label", &w, &h);
    if (labels.size() != scan.size())
      throw FormatError(labels_path, "label", std::to_string(labels.size()) + " points, but the scan has " + std::to_string(scan.size()));
    Stopwatch sw;
    const auto rec = recognizeLabels(*scan.cloud, labels, model, params);
    const double ms = sw.ms();
    if (as_json) {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& r : rec) arr.push_back(toJson(r));
      nlohmann::json j = {{"input", scan.source.empty() ? input : scan.source}, {"model", model_path}, {"ms", ms}, {"segments", arr}};
      if (!scene.annotation.empty()) j["score"] = toJson(scoreRecognitions(scene.annotation, rec));
      std::cout << j.dump(2) << "\n";
      return;
    }
    for (const auto& r : rec) {
      std::printf("label %3u  %-16s Q %9.3g  p(O) %.3f  e %6.1f  colour %5.3f  centroid (%.3f, %.3f, %.3f) m  phi %5.0f theta %3.0f  %d voxels%s%s%s%s\n",
                  r.label, r.known ? r.name.c_str() : "unknown", r.q, r.confidence, r.error, r.colour_difference, r.centroid.x(),
                  r.centroid.y(), r.centroid.z(), r.phi_deg, r.theta_deg, r.voxels, r.reason.empty() ? "" : "  ", r.reason.c_str(),
                  r.known || r.best_name.empty() ? "" : " (best: ", r.known || r.best_name.empty() ? "" : (r.best_name + ")").c_str());
    }
    if (!scene.annotation.empty()) std::printf("score %.3f of %zu annotated objects\n", scoreRecognitions(scene.annotation, rec).score, scene.annotation.size());
    std::printf("%zu segments in %.1f ms\n", rec.size(), ms);
  });
}

}  // namespace rasor::cli
