// rasor-cli segment: run one algorithm on a scan and write x y z rgba label segment.
#include <nlohmann/json.hpp>

#include <iostream>

#include "app/rasor-cli/commands.h"
#include "core/selection/selector.h"
#include "core/io/scene.h"
#include "core/segmentation/segmenter.h"

namespace rasor::cli {

void addSegmentCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("segment", "Segment a scan; writes a PCD with x y z rgba label segment");
  static std::string algorithm, params_file, input, output, selector;
  static std::vector<std::string> sets;
  static bool as_json = false;
  static std::size_t scan_index = 0;
  cmd->add_option("-a,--algorithm", algorithm, "Algorithm name (see 'rasor-cli algorithms')");
  cmd->add_option("--selector", selector, "Let this selector (rasor-cli train-selector) choose algorithm and parameter set");
  cmd->add_option("-p,--params", params_file, "Parameter-set JSON file")->check(CLI::ExistingFile);
  cmd->add_option("-s,--set", sets, "Override one parameter: key=value (repeatable)");
  cmd->add_option("-i,--input", input, "PCD/PLY file or scene")->required();
  cmd->add_option("--scan", scan_index, "Scan index within a scene");
  cmd->add_option("-o,--output", output, "Output PCD (label = object candidates 1..N, segment = all segments)")->required();
  cmd->add_flag("--json", as_json, "Print a JSON summary with timings");
  cmd->callback([] {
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
      for (const auto& a : sets) params.assign(SegmenterRegistry::instance().get(algorithm).schema(), a);
    }
    const Segmenter& seg = SegmenterRegistry::instance().get(algorithm);
    const Segmentation result = seg.segment(scan, params);
    saveLabelledPcd(output, *scan.cloud, {{"label", &result.labels}, {"segment", &result.segment_labels}});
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
                          {"timings", t}};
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
