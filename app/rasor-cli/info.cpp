// rasor-cli info FILE|SCENE: points, valid points, organization, fields, bounds, ground truth.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>

#include "app/rasor-cli/commands.h"
#include "core/io/scene.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmenter.h"

namespace rasor::cli {

namespace {
nlohmann::json describe(const Scan& s) {
  Eigen::Vector3f lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  std::size_t valid = 0;
  for (const auto& p : s.cloud->points) {
    if (!isFinite(p)) continue;
    ++valid;
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  nlohmann::json j = {{"source", s.source},
                      {"points", s.size()},
                      {"valid_points", valid},
                      {"organized", s.organized()},
                      {"width", s.cloud->width},
                      {"height", s.cloud->height},
                      {"bounds_min", {lo.x(), lo.y(), lo.z()}},
                      {"bounds_max", {hi.x(), hi.y(), hi.z()}},
                      {"fields", s.fields},
                      {"ground_truth", s.hasGroundTruth()}};
  // `rasor-cli segment` writes `label` (object candidates 1..N) next to `segment`: a result, not
  // ground truth in the mOSD encoding.
  if (s.hasGroundTruth() && std::find(s.fields.begin(), s.fields.end(), "segment") != s.fields.end()) {
    std::map<std::uint32_t, std::size_t> counts;
    for (auto l : s.gt_labels)
      if (l) ++counts[l];
    nlohmann::json objs = nlohmann::json::array();
    for (auto [id, n] : counts) objs.push_back({{"label", id}, {"points", n}});
    j["ground_truth"] = false;
    j["segmentation"] = {{"object_candidates", objs}};
    return j;
  }
  if (s.up_known) j["up"] = {s.up.x(), s.up.y(), s.up.z()};
  if (s.hasGroundTruth()) {
    std::map<std::uint32_t, std::size_t> counts;
    for (auto id : s.groundTruthObjects())
      if (id) ++counts[id];
    nlohmann::json objs = nlohmann::json::array();
    for (auto [id, n] : counts) {
      nlohmann::json o = {{"id", id}, {"points", n}};
      auto it = s.object_names.find(id);
      if (it != s.object_names.end()) o["name"] = it->second;
      objs.push_back(o);
    }
    j["gt_objects"] = objs;
  }
  return j;
}
}  // namespace

void addInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a scan file (PCD/PLY) or a scene");
  static std::string input;
  static bool as_json = false;
  static int scans = 1;
  cmd->add_option("input", input, "PCD or PLY file, scene folder, scene.json or scene description")->required();
  cmd->add_flag("--json", as_json, "Print JSON");
  cmd->add_option("--scans", scans, "Scans to render for a scene description")->check(CLI::PositiveNumber);
  cmd->callback([] {
    if (isParameterSetFile(input)) {
      const ParameterSet set = loadParameterSetFile(input);
      std::cout << (as_json ? set.toJson().dump(2) : "parameter set '" + set.name() + "' for " + set.algorithm() + ": valid\n" + set.toJson()["params"].dump(2)) << "\n";
      return;
    }
    const Scene scene = openScene(input, scans);
    nlohmann::json j = {{"scene", scene.name}, {"group", scene.group}, {"path", scene.path},
                        {"annotation", scene.annotation}, {"scans", scene.scanCount()}};
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t i = 0; i < scene.scanCount(); ++i) per.push_back(describe(scene.scan(i)));
    j["scan_info"] = per;
    if (as_json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "scene       " << scene.name << (scene.group.empty() ? "" : " (" + scene.group + ")") << "\n";
    if (!scene.annotation.empty()) {
      std::cout << "annotation ";
      for (const auto& a : scene.annotation) std::cout << " " << a;
      std::cout << "\n";
    }
    for (const auto& s : per) {
      std::cout << "scan        " << s["source"].get<std::string>() << "\n"
                << "  points    " << s["points"] << " (" << s["valid_points"] << " valid)\n"
                << "  organized " << (s["organized"].get<bool>() ? "yes" : "no") << " " << s["width"] << " x " << s["height"] << "\n"
                << "  fields    " << [&] { std::string f; for (auto& x : s["fields"]) f += (f.empty() ? "" : " ") + x.get<std::string>(); return f.empty() ? std::string("(generated)") : f; }() << "\n"
                << "  bounds    " << s["bounds_min"].dump() << " .. " << s["bounds_max"].dump() << " m\n";
      if (s.contains("up")) std::cout << "  up        " << s["up"].dump() << "\n";
      if (s.contains("segmentation")) {
        const auto& objs = s["segmentation"]["object_candidates"];
        std::cout << "  segmentation result: " << objs.size() << " object candidate(s):";
        for (const auto& o : objs) std::cout << " " << o["label"] << "(" << o["points"] << ")";
        std::cout << "\n";
      } else if (s["ground_truth"].get<bool>()) {
        std::cout << "  ground truth objects " << s["gt_objects"].size() << ":";
        for (const auto& o : s["gt_objects"])
          std::cout << " " << (o.contains("name") ? o["name"].get<std::string>() : std::to_string(o["id"].get<int>())) << "("
                    << o["points"] << ")";
        std::cout << "\n";
      } else {
        std::cout << "  ground truth none\n";
      }
    }
  });
}

}  // namespace rasor::cli
