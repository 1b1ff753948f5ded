// rasor-cli segment: run one algorithm on a scan and write x y z rgba label segment.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/common/input_file.h"
#include "core/segmentation/lookup.h"
#include "core/recognition/model.h"
#include "core/selection/recursive.h"
#include "core/selection/selector.h"
#include "core/io/label_export.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"

namespace rasor::cli {

void addSegmentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("segment", "Segment a scan; writes a PCD with x y z rgba label segment");
  static std::string algorithm, params_file, input, output, selector, model_path, label_png;
  static std::vector<std::string> sets, refine;
  static RecursionOptions recursion;
  static bool as_json = false;
  static std::size_t scan_index = 0;
  cmd->add_option("-a,--algorithm", algorithm, "Algorithm name (see 'rasor-cli algorithms')");
  cmd->add_option("--selector", selector, "Let this selector (rasor-cli train-selector) choose algorithm and parameter set");
  cmd->add_option("-p,--params", params_file, "Parameter-set JSON file")->check(CLI::ExistingFile);
  cmd->add_option("-s,--set", sets, "Override one parameter: key=value (repeatable)");
  cmd->add_option("-i,--input", input, "PCD/PLY file or scene")->required();
  cmd->add_option("--scan", scan_index, "Scan index within a scene");
  cmd->add_option("-o,--output", output,
                  "Output .pcd or .ply (label = object candidates 1..N, segment = all segments)")->required();
  cmd->add_option("--label-png", label_png, "Also write the object labels as a 16-bit PNG (organized scans)");
  cmd->add_option("--refine", refine,
                  "Segment unrecognised candidates again with ALG or ALG:SET.json (repeatable: one per depth, the last repeats); needs --model");
  cmd->add_option("--model", model_path, "Recognition model for --refine (rasor-cli train)");
  cmd->add_option("--depth", recursion.max_depth, "Refinement levels below the scene")->check(CLI::Range(0, kMaxRecursionDepth))->capture_default_str();
  cmd->add_option("--min-points", recursion.min_points, "Candidates with fewer points are not refined")
      ->check(CLI::Range(1, kMaxRecursionMinPoints))
      ->capture_default_str();
  static bool no_join = false;
  cmd->add_flag("--no-join", no_join,
                "With --refine: do not join touching candidates whose union is recognised (a known object cut into parts)");
  cmd->add_flag("--json", as_json, "Print a JSON summary with timings");
  cmd->callback([] {
    recursion.join = !no_join;
    if (!refine.empty() && model_path.empty()) throw ParameterError("segment", "--model", "--refine needs a recognition model");
    if (algorithm.empty() == selector.empty()) throw ParameterError("segment", "--algorithm/--selector", "give exactly one of them");
    if (!selector.empty() && !params_file.empty()) throw ParameterError("segment", "--params", "the selector chooses the parameter set");
    const Scene scene = openScene(input);
    const Scan scan = scene.scan(scan_index);
    ParameterSet params;
    if (selector.empty()) {
      params = buildParameterSet(algorithm, params_file, sets);
    } else {
      params = AlgorithmSelector::load(selector).choose(scan);
      algorithm = params.algorithm();
      const ParameterSchema& schema = SegmenterRegistry::instance().get(algorithm).schema();
      for (const auto& a : sets) params.assign(schema, a);
      if (!sets.empty()) params.checkRules(schema, "--set");
    }
    Segmentation result;
    nlohmann::json recursive;
    if (refine.empty()) {
      result = SegmenterRegistry::instance().get(algorithm).segment(scan, params);
    } else {
      std::vector<ParameterSet> stages{params};
      for (const auto& r : refine) {
        const auto colon = r.find(':');
        segmenterNamedIn(r.substr(0, colon), "--refine");  // names the option when unknown
        stages.push_back(buildParameterSet(r.substr(0, colon), colon == std::string::npos ? "" : r.substr(colon + 1), {}));
      }
      requireRegularFile(model_path);  // a FIFO would block the model reader
      const VfhModel model = VfhModel::load(model_path);
      const RecursiveSegmentation rs = segmentRecursively(scan, stages, model, recursion);
      result = rs.segmentation;
      nlohmann::json names = nlohmann::json::array();
      for (const auto& r : rs.recognitions) names.push_back(r.known ? nlohmann::json(r.name) : nlohmann::json(nullptr));
      recursive = {{"attempts", rs.attempts}, {"splits", rs.splits}, {"joins", rs.joins}, {"recognised", names}};
    }
    const std::vector<LabelField> fields{{"label", &result.labels}, {"segment", &result.segment_labels}};
    if (std::filesystem::path(output).extension() == ".ply")
      saveLabelledPly(output, *scan.cloud, fields);
    else
      saveLabelledPcd(output, *scan.cloud, fields);
    if (!label_png.empty()) saveLabelPng(label_png, result.labels, scan.cloud->width, scan.cloud->height);
    if (as_json) {
      nlohmann::json t = nlohmann::json::array();
      for (const auto& st : result.timings) t.push_back({{"stage", st.stage}, {"ms", st.ms}});
      nlohmann::json j = {{"input", scan.source.empty() ? input : scan.source},
                          {"output", output},
                          {"algorithm", algorithm},
                          {"parameter_set", params.name()},
                          {"params", params.toJson()["params"]},
                          {"points", scan.size()},
                          {"segments", result.segments.size()},
                          {"objects", result.objectCount()},
                          {"total_ms", result.totalMs()},
                          {"timings", t},
                          {"notes", result.diagnostics.notes}};
      if (!recursive.is_null()) j["recursive"] = recursive;
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << output << ": " << result.objectCount() << " object candidates, " << result.segments.size()
                << " segments in " << result.totalMs() << " ms\n";
    }
  });
}

void addAlgorithmsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("algorithms", "List algorithms with their parameter schemas (JSON)");
  cmd->callback([] {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& name : SegmenterRegistry::instance().names()) {
      const Segmenter& s = SegmenterRegistry::instance().get(name);
      arr.push_back({{"name", name}, {"description", s.description()}, {"parameters", s.schema().toJson()}});
    }
    std::cout << arr.dump(2) << "\n";
  });
}

}  // namespace rasor::cli
