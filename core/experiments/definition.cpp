#include "core/experiments/definition.h"

#include <cmath>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/json.h"
#include "core/common/error.h"
#include "core/segmentation/lookup.h"
#include "core/common/input_file.h"
#include "core/experiments/bench.h"
#include "core/experiments/scores.h"
#include "core/scoring/evaluate.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace fs = std::filesystem;
using nlohmann::json;

std::string formatValue(const ParamValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  std::ostringstream os;
  os << std::get<double>(v);
  return os.str();
}

std::size_t ExperimentDefinition::gridSize() const {
  std::size_t n = 1;
  for (const auto& a : grid) n *= a.values.size();
  return n;
}

json ExperimentDefinition::canonical() const {
  json grid_json = json::array();
  for (const auto& a : grid) {
    json vals = json::array();
    for (const auto& v : a.values) {
      if (const auto* s = std::get_if<std::string>(&v)) vals.push_back(*s);
      else vals.push_back(std::get<double>(v));
    }
    grid_json.push_back({{"key", a.key}, {"values", vals}});
  }
  return {{"algorithm", algorithm}, {"base", base.toJson()["params"]}, {"grid", grid_json},
          {"scenes", scene_entries}, {"scans_per_scene", scans_per_scene}, {"scores", scores}};
}

std::vector<double> expandRange(double min, double max, double step, const std::string& source, const std::string& key) {
  if (!(step > 0) || !std::isfinite(step)) throw ParameterError(source, key, "grid step must be positive");
  if (!(max >= min)) throw ParameterError(source, key, "grid max is below min");
  const double n = std::floor((max - min) / step + 1e-3);
  if (n > 10000) throw ParameterError(source, key, "grid range has more than 10000 values");
  std::vector<double> out;
  for (int i = 0; i <= static_cast<int>(n); ++i) {
    // Rounded to 1e-9 so 0.1 + 2 * 0.1 prints and compares as 0.3.
    out.push_back(std::round((min + i * step) * 1e9) / 1e9);
  }
  return out;
}

namespace {

ParamValue jsonToValue(const json& v, const ParameterSpec& spec, const std::string& source) {
  if (v.is_string()) return spec.type == ParamType::Choice ? ParamValue(v.get<std::string>()) : parseValue(spec, v.get<std::string>(), source);
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_number()) return v.get<double>();
  throw ParameterError(source, spec.key, std::string("grid value must be a number, boolean or name, got ") + v.type_name());
}

}  // namespace

ExperimentDefinition parseExperimentDefinition(const json& j, const std::string& source, const std::string& base_dir) {
  if (!j.is_object()) throw FormatError(source, "", "experiment definition must be a JSON object");
  static const std::set<std::string> known = {"name", "description", "algorithm", "base", "grid",
                                              "scenes", "scans_per_scene", "scores"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()))
      throw FormatError(source, it.key(), "unknown key (expected name, description, algorithm, base, grid, scenes, "
                                          "scans_per_scene, scores)");
  ExperimentDefinition d;
  d.source = source;
  d.base_dir = base_dir;
  d.raw = j;
  if (!j.contains("algorithm") || !j["algorithm"].is_string()) throw FormatError(source, "algorithm", "must name an algorithm");
  d.algorithm = j["algorithm"].get<std::string>();
  const Segmenter& seg = segmenterNamedIn(d.algorithm, source);
  const ParameterSchema& schema = seg.schema();
  if (j.contains("name") && !j["name"].is_string()) throw FormatError(source, "name", "must be a string");
  if (j.contains("description") && !j["description"].is_string()) throw FormatError(source, "description", "must be a string");
  d.name = j.value("name", source.empty() ? d.algorithm : fs::path(source).stem().string());

  // Base set: defaults, a parameter-set file, or inline key: value.
  d.base = seg.defaults();
  if (j.contains("base")) {
    const json& b = j["base"];
    if (b.is_string()) {
      fs::path p = b.get<std::string>();
      if (p.is_relative()) p = fs::path(base_dir) / p;
      try {
        d.base = ParameterSet::load(p.string(), d.algorithm, schema);
      } catch (const IoError& e) {
        throw IoError(source, "base", e.what());  // names the definition, then the set file
      }
    } else if (b.is_object()) {
      d.base = ParameterSet::fromJson(json{{"params", b}}, d.algorithm, schema, source + ": base");
    } else {
      throw FormatError(source, "base", "must be a parameter-set file name or an object of key: value");
    }
  }
  d.base.setName(d.name + "-base");

  if (j.contains("grid")) {
    const json& g = j["grid"];
    if (!g.is_object()) throw FormatError(source, "grid", "must be an object of key: values");
    for (auto it = g.begin(); it != g.end(); ++it) {
      const ParameterSpec& spec = schema.at(it.key(), source + ": grid");
      GridAxis axis;
      axis.key = spec.key;
      std::vector<json> raw_values;
      if (it.value().is_array()) {
        for (const auto& v : it.value()) raw_values.push_back(v);
      } else if (it.value().is_object()) {
        const json& r = it.value();
        for (const char* k : {"min", "max", "step"})
          if (!r.contains(k) || !r[k].is_number())
            throw FormatError(source, "grid." + spec.key, std::string("range needs numeric min, max and step (") + k + " missing)");
        if (spec.type == ParamType::Choice) throw ParameterError(source, spec.key, "a choice parameter needs a list of names");
        for (double v : expandRange(r["min"].get<double>(), r["max"].get<double>(), r["step"].get<double>(), source, spec.key))
          raw_values.push_back(v);
      } else {
        raw_values.push_back(it.value());
      }
      if (raw_values.empty()) throw ParameterError(source, spec.key, "grid axis has no values");
      for (const auto& v : raw_values) {
        ParamValue pv = schema.validate(spec, jsonToValue(v, spec, source), source + ": grid");
        for (const auto& prev : axis.values)
          if (prev == pv) throw ParameterError(source, spec.key, "grid value " + formatValue(pv) + " is listed twice");
        axis.values.push_back(pv);
      }
      // Checked per axis: the product of many axes would overflow before the final check.
      if (d.gridSize() * axis.values.size() > 1000000 || axis.values.size() > 1000000)
        throw ParameterError(source, "grid", "expands to more than a million parameter sets");
      d.grid.push_back(std::move(axis));
    }
  }
  if (d.gridSize() > 1000000) throw ParameterError(source, "grid", "expands to more than a million parameter sets");
  // Cross-field rules on every combination, before anything runs (not one failure per experiment).
  if (!schema.rules().empty()) {
    const std::vector<ParameterSet> sets = expandGrid(d);
    for (const auto& set : sets) {
      try {
        set.checkRules(schema, source + ": grid");
      } catch (const ParameterError& e) {
        std::string values;
        for (const auto& a : d.grid) values += (values.empty() ? "" : ", ") + a.key + "=" + formatValue(set.value(a.key));
        throw ParameterError(e.source(), e.field(), e.problem() + " (grid combination " + values + ")");
      }
    }
  }

  if (!j.contains("scenes")) throw FormatError(source, "scenes", "missing: list the scene folders, globs or scan files");
  const json& sc = j["scenes"];
  if (sc.is_string()) d.scene_entries.push_back(sc.get<std::string>());
  else if (sc.is_array()) {
    for (const auto& e : sc) {
      if (!e.is_string()) throw FormatError(source, "scenes", "entries must be paths");
      d.scene_entries.push_back(e.get<std::string>());
    }
  } else {
    throw FormatError(source, "scenes", "must be a path or a list of paths");
  }
  if (d.scene_entries.empty()) throw FormatError(source, "scenes", "list is empty");

  if (j.contains("scans_per_scene")) {
    if (!j["scans_per_scene"].is_number_integer() || j["scans_per_scene"].get<long long>() < 0 || j["scans_per_scene"].get<long long>() > 1000000)
      throw ParameterError(source, "scans_per_scene", "must be an integer from 0 to 1000000 (0 = all scans)");
    d.scans_per_scene = j["scans_per_scene"].get<int>();
  }

  json scores = j.value("scores", json::array({"overlap_f"}));
  if (scores.is_string()) scores = json::array({scores});
  if (!scores.is_array() || scores.empty()) throw FormatError(source, "scores", "must be a non-empty list of score names");
  std::set<std::string> seen;
  for (const auto& s : scores) {
    auto score = makeScore(s, source);  // validates name and options
    if (!seen.insert(score->name()).second) throw ParameterError(source, "scores", "score '" + score->name() + "' is listed twice");
    d.scores.push_back(s.is_string() ? json{{"name", s}} : s);
  }
  return d;
}

ExperimentDefinition loadExperimentDefinition(const std::string& path) {
  const json j = readJsonFile(path);
  return parseExperimentDefinition(j, path, fs::absolute(path).parent_path().string());
}

std::vector<ParameterSet> expandGrid(const ExperimentDefinition& def) {
  const ParameterSchema& schema = SegmenterRegistry::instance().get(def.algorithm).schema();
  const std::size_t n = def.gridSize();
  std::vector<ParameterSet> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    ParameterSet s = def.base;
    std::size_t rest = i;
    for (std::size_t a = def.grid.size(); a-- > 0;) {
      const auto& axis = def.grid[a];
      s.set(schema, axis.key, axis.values[rest % axis.values.size()], def.source);
      rest /= axis.values.size();
    }
    s.setName(def.algorithm + "-" + std::to_string(i));
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

bool hasGlob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

void addScene(const std::string& path, const ExperimentDefinition& def, std::vector<SweepScene>& out) {
  const int synthetic = def.scans_per_scene > 0 ? def.scans_per_scene : 1;
  SweepScene s;
  s.scene = openScene(path, synthetic);
  s.name = s.scene.name.empty() ? fs::path(path).stem().string() : s.scene.name;
  s.group = s.scene.group;
  if (s.group.empty()) s.group = mosdCategory(fs::path(path).stem().string());
  if (s.group.empty()) s.group = fs::path(path).parent_path().filename().string();
  const std::size_t have = s.scene.scanCount();
  if (have == 0) throw IoError(path, "", "scene has no scans");
  s.scans = def.scans_per_scene > 0 ? std::min<std::size_t>(have, def.scans_per_scene) : have;
  out.push_back(std::move(s));
}

/// A folder without scene.json: its scenes (sub-folders with scene.json, scene descriptions), or
/// else each scan file as a scene.
void addFolder(const fs::path& dir, const ExperimentDefinition& def, std::vector<SweepScene>& out) {
  std::vector<std::string> scenes;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && fs::exists(e.path() / "scene.json")) scenes.push_back(e.path().string());
    else if (e.is_regular_file() && e.path().extension() == ".json" && e.path().filename() != "scene.json")
      scenes.push_back(e.path().string());
  }
  if (scenes.empty()) {
    for (const auto& f : listScanFiles(dir.string())) addScene(f, def, out);
    return;
  }
  std::sort(scenes.begin(), scenes.end(), [](const std::string& a, const std::string& b) {
    return naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  for (const auto& s : scenes) addScene(s, def, out);
}

}  // namespace

std::vector<SweepScene> resolveScenes(const ExperimentDefinition& def) {
  std::vector<SweepScene> out;
  for (const auto& entry : def.scene_entries) {
    fs::path p = entry;
    if (p.is_relative()) p = fs::path(def.base_dir) / p;
    const std::size_t before = out.size();
    if (hasGlob(p.filename().string())) {
      const fs::path dir = p.parent_path();
      if (!fs::is_directory(dir)) throw IoError(def.source, "scenes", "folder of '" + entry + "' does not exist");
      std::vector<std::string> matches;
      for (const auto& e : fs::directory_iterator(dir))
        if (fnmatch(p.filename().c_str(), e.path().filename().c_str(), 0) == 0) matches.push_back(e.path().string());
      std::sort(matches.begin(), matches.end(), [](const std::string& a, const std::string& b) {
        return naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
      });
      for (const auto& m : matches) {
        if (fs::is_directory(m) && !fs::exists(fs::path(m) / "scene.json")) addFolder(m, def, out);
        else addScene(m, def, out);
      }
    } else if (!fs::exists(p)) {
      throw IoError(def.source, "scenes", "'" + entry + "' does not exist");
    } else if (fs::is_directory(p) && !fs::exists(p / "scene.json")) {
      addFolder(p, def, out);
    } else {
      addScene(p.string(), def, out);
    }
    if (out.size() == before) throw IoError(def.source, "scenes", "'" + entry + "' matches no scene");
  }
  std::set<std::string> names;
  for (auto& s : out) {
    std::string n = s.name;
    for (int k = 2; !names.insert(n).second; ++k) n = s.name + "#" + std::to_string(k);
    s.name = n;
  }
  return out;
}

}  // namespace rasor
