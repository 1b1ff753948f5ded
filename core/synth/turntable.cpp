#include "core/synth/turntable.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/synth/virtual_kinect.h"

namespace rasor::synth {

std::vector<TurntableView> turntableViews(const TurntableOptions& o) {
  if (!(o.step_deg > 0.f) || o.step_deg > 360.f) throw ParameterError("turntable", "step_deg", "must be in (0, 360]");
  const double per_turn = 360.0 / double(o.step_deg);
  const long n_phi = std::lround(per_turn);
  // Views must close the circle evenly, otherwise the last step would be shorter.
  if (std::fabs(per_turn - double(n_phi)) > 1e-4) throw ParameterError("turntable", "step_deg", "must divide 360");
  if (o.elevations_deg.empty()) throw ParameterError("turntable", "elevations", "needs at least one elevation");
  for (float e : o.elevations_deg)
    if (!(e >= 0.f && e <= 85.f)) throw ParameterError("turntable", "elevations", "must be between 0 and 85 deg");
  if (!(o.distance >= 0.5f && o.distance <= 3.5f)) throw ParameterError("turntable", "distance", "must be between 0.5 and 3.5 m");
  std::vector<TurntableView> out;
  for (float e : o.elevations_deg)
    for (long p = 0; p < n_phi; ++p) {
      TurntableView v;
      v.index = static_cast<int>(out.size());
      v.phi_deg = static_cast<float>(double(p) * double(o.step_deg));
      v.theta_deg = e;
      char name[32];
      std::snprintf(name, sizeof name, "view_%04d.pcd", v.index);
      v.file = name;
      out.push_back(v);
    }
  return out;
}

nlohmann::json turntableScene(const std::string& object, const TurntableView& v, const TurntableOptions& o) {
  using nlohmann::json;
  json j;
  j["name"] = object + "-turntable";
  j["group"] = "turntable";
  j["seed"] = o.seed;
  // Aim a little above the plate so the object's middle sits near the image centre.
  j["camera"] = {{"target", {0, 0, 0.08}}, {"elevation_deg", v.theta_deg}, {"distance", o.distance}, {"azimuth_deg", 0}, {"up", {0, 0, 1}}};
  j["furniture"] = json::array({
      {{"name", "turntable plate"}, {"type", "cylinder"}, {"position", {0, 0, -0.01}}, {"radius", 0.2}, {"height", 0.02},
       {"material", {{"texture", "noise"}, {"color", {200, 200, 196}}, {"amplitude", 4}, {"scale", 0.05}}}},
      {{"name", "stand"}, {"type", "cylinder"}, {"position", {0, 0, -0.38}}, {"radius", 0.05}, {"height", 0.72}, {"material", {90, 90, 94}}},
      {{"name", "floor"}, {"type", "plane"}, {"point", {0, 0, -0.74}}, {"normal", {0, 0, 1}},
       {"material", {{"texture", "checker"}, {"colors", {{150, 148, 142}, {128, 126, 120}}}, {"period", 0.3}}}},
  });
  // The virtual scene's source is the object file itself (renderTurntableView), so a path becomes
  // its file name, resolved against its own folder: the parser confines model paths to the
  // description's folder and refuses absolute ones.
  const bool is_path = object.find('/') != std::string::npos || object.find('.') != std::string::npos;
  json obj = {{"model", is_path ? std::filesystem::path(object).filename().string() : object}, {"position", {0, 0, 0}}, {"yaw_deg", v.phi_deg}};
  j["objects"] = json::array({obj});
  return j;
}

Scan renderTurntableView(const std::string& object, const TurntableView& v, const TurntableOptions& o) {
  const auto d = parseSceneDescription(turntableScene(object, v, o), object);
  return renderScan(*d, v.index, o.seed);
}

std::vector<TurntableView> writeTurntable(const std::string& object, const std::string& folder, const TurntableOptions& o,
                                          void (*on_view)(std::size_t, std::size_t)) {
  namespace fs = std::filesystem;
  const auto views = turntableViews(o);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder, "", "cannot create folder: " + ec.message());
  nlohmann::json index;
  index["object"] = object;
  index["step_deg"] = o.step_deg;
  index["elevations_deg"] = o.elevations_deg;
  index["distance"] = o.distance;
  index["seed"] = o.seed;
  index["views"] = nlohmann::json::array();
  for (const auto& v : views) {
    const Scan s = renderTurntableView(object, v, o);
    saveLabelledPcd((fs::path(folder) / v.file).string(), *s.cloud, {{"label", &s.gt_labels}});
    index["views"].push_back({{"index", v.index}, {"file", v.file}, {"phi_deg", v.phi_deg}, {"theta_deg", v.theta_deg}});
    if (on_view) on_view(std::size_t(v.index) + 1, views.size());
  }
  const std::string path = (fs::path(folder) / "views.json").string();
  writeFileAtomic(path, index.dump(1) + "\n");
  return views;
}

}  // namespace rasor::synth
