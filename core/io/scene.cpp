#include "core/io/scene.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/strings.h"
#include "core/common/json.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/input_file.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rasor {

namespace {

/// Marker file inside a scene folder while writeScene is still writing it (from the first scan
/// to scene.json); openScene refuses a folder that holds it, so an interrupted synth is never
/// taken for a scene of fewer scans.
constexpr const char* kIncompleteMarker = ".rasor-incomplete";

Eigen::Vector3f readUp(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw FormatError(path, "up", "must be an array of three numbers");
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) throw FormatError(path, "up", "must be an array of three numbers");
    v[k] = j[k].get<float>();
  }
  if (v.norm() < 1e-6f) throw FormatError(path, "up", "must not be the zero vector");
  return v.normalized();
}

Scene sceneFromJson(const json& j, const std::string& file) {
  if (!j.is_object()) throw FormatError(file, "", "scene.json must be a JSON object");
  Scene s;
  s.path = fs::path(file).parent_path().string();
  auto str = [&](const char* key, const std::string& def) {
    if (!j.contains(key)) return def;
    if (!j[key].is_string()) throw FormatError(file, key, "must be a string");
    return j[key].get<std::string>();
  };
  s.name = str("name", fs::path(s.path).filename().string());
  s.group = str("group", "");
  if (j.contains("up")) {
    s.up = readUp(j["up"], file);
    s.up_known = true;
  }
  if (j.contains("annotation")) {
    if (!j["annotation"].is_array()) throw FormatError(file, "annotation", "must be an array of object names");
    for (const auto& a : j["annotation"]) {
      if (!a.is_string()) throw FormatError(file, "annotation", "must be an array of object names");
      s.annotation.push_back(a.get<std::string>());
    }
  }
  if (j.contains("object_names")) {
    if (!j["object_names"].is_object()) throw FormatError(file, "object_names", "must map object ids to names");
    for (auto it = j["object_names"].begin(); it != j["object_names"].end(); ++it) {
      if (!it.value().is_string()) throw FormatError(file, "object_names." + it.key(), "must be a string");
      const std::string& key = it.key();
      const bool digits = !key.empty() && key.size() <= 10 && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits || std::stoull(key) > 0xFFFFFFFFull)
        throw FormatError(file, "object_names." + key.substr(0, 30), "key must be an object id (an integer from 0 to 4294967295)");
      s.object_names[static_cast<std::uint32_t>(std::stoull(key))] = it.value().get<std::string>();
    }
  }
  if (!j.contains("scans") || !j["scans"].is_array()) throw FormatError(file, "scans", "must be an array of scan file names");
  for (const auto& f : j["scans"]) {
    if (!f.is_string()) throw FormatError(file, "scans", "entries must be file names");
    s.scan_files.push_back(f.get<std::string>());
  }
  if (s.scan_files.empty()) throw FormatError(file, "scans", "lists no scan");
  return s;
}

SceneDescriptionReader& descriptionReader() {
  static SceneDescriptionReader reader = nullptr;
  return reader;
}

}  // namespace

void registerSceneDescriptionReader(SceneDescriptionReader reader) { descriptionReader() = reader; }

std::string Scene::scanPath(std::size_t i) const {
  if (i >= scan_files.size()) throw Error(path, "scans", "scan " + std::to_string(i) + " does not exist");
  const fs::path p(scan_files[i]);
  return p.is_absolute() ? p.string() : (fs::path(path) / p).string();
}

Scan Scene::scan(std::size_t i) const {
  if (i >= scanCount()) throw Error(path, "scans", "scan " + std::to_string(i) + " of " + std::to_string(scanCount()) + " does not exist");
  Scan s = description ? description->render(static_cast<int>(i), seed) : loadScan(scanPath(i));
  if (up_known) {
    s.up = up;
    s.up_known = true;
  }
  for (const auto& [id, n] : object_names) s.object_names[id] = n;
  return s;
}

Scene openScene(const std::string& path, int synthetic_scans) {
  if (!fs::exists(path)) throw IoError(path, "", "does not exist");
  if (fs::is_directory(path)) {
    if (fs::exists(fs::path(path) / kIncompleteMarker))
      throw FormatError(path, kIncompleteMarker, "the folder was not completely written (an interrupted synth or recording); write it again");
    const fs::path sj = fs::path(path) / "scene.json";
    if (fs::exists(sj)) return sceneFromJson(readJsonFile(sj.string()), sj.string());
    Scene s;
    s.path = path;
    s.name = fs::path(path).filename().string();
    for (const auto& e : fs::directory_iterator(path)) {
      const std::string ext = lower(e.path().extension().string());
      if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) s.scan_files.push_back(e.path().filename().string());
    }
    std::sort(s.scan_files.begin(), s.scan_files.end());
    if (s.scan_files.empty()) throw IoError(path, "", "folder has no scene.json and no .pcd or .ply files");
    return s;
  }
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".json") {
    const json j = readJsonFile(path);
    Scene s;
    s.path = path;
    if (const SceneDescriptionReader read = descriptionReader(); read && read(j, path, s)) {
      s.synthetic_scans = std::max(1, synthetic_scans);
      return s;
    }
    return sceneFromJson(j, path);
  }
  if (ext == ".pcd" || ext == ".ply") {
    Scene s;
    s.path = fs::path(path).parent_path().string();
    s.name = fs::path(path).stem().string();
    s.scan_files.push_back(fs::absolute(path).string());
    return s;
  }
  throw FormatError(path, "", "not a scene: expected a folder, scene.json, scene description, .pcd or .ply");
}

void saveSceneJson(const Scene& s, const std::string& folder) {
  json j;
  j["name"] = s.name;
  j["group"] = s.group;
  if (s.up_known) j["up"] = {s.up.x(), s.up.y(), s.up.z()};
  j["annotation"] = s.annotation;
  json names = json::object();
  for (const auto& [id, n] : s.object_names) names[std::to_string(id)] = n;
  j["object_names"] = names;
  j["scans"] = s.scan_files;
  writeFileAtomic((fs::path(folder) / "scene.json").string(), j.dump(2) + "\n");
}

Scene writeScene(const Scene& scene, const std::string& folder, void (*on_scan)(std::size_t, std::size_t)) {
  Scene out = scene;
  out.description.reset();
  out.synthetic_scans = 0;
  out.path = folder;
  out.scan_files.clear();
  const std::size_t n = scene.scanCount();
  const fs::path marker = fs::path(folder) / kIncompleteMarker;
  for (std::size_t i = 0; i < n; ++i) {
    const Scan s = scene.scan(i);
    if (i == 0) {
      // Created only once the first scan rendered or loaded: bad input leaves no folder. The
      // marker stays until scene.json is written, so an interrupted write is never taken for
      // a scene folder of fewer scans.
      std::error_code ec;
      fs::create_directories(folder, ec);
      if (ec) throw IoError(folder, "", "cannot create folder: " + ec.message());
      writeFileAtomic(marker.string(), "written by rasor; removed when scene.json is complete\n");
    }
    char name[32];
    std::snprintf(name, sizeof name, "scan_%03zu.pcd", i);
    std::vector<LabelField> fields;
    if (s.hasGroundTruth()) fields.push_back({"label", &s.gt_labels});
    saveLabelledPcd((fs::path(folder) / name).string(), *s.cloud, fields);
    out.scan_files.push_back(name);
    if (i == 0) {
      out.up = s.up;
      out.up_known = s.up_known;
      for (const auto& [id, nm] : s.object_names) out.object_names[id] = nm;
    }
    if (on_scan) on_scan(i + 1, n);
  }
  saveSceneJson(out, folder);
  std::error_code ec;
  fs::remove(marker, ec);
  return out;
}

}  // namespace rasor
