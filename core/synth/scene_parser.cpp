// Scene descriptions: JSON files under scenes/ that the virtual Kinect renders.
//
// Format (units: metres, degrees, colours 0..255; world frame right-handed with +z up unless
// camera.up says otherwise). Unknown keys are errors (typos must not pass silently); a
// "comment" key is allowed everywhere and ignored.
//
// {
//   "name": "default",                  required string
//   "group": "tabletop",                optional string ("")
//   "seed": 1,                          optional unsigned integer (1): default noise seed
//   "camera": {                         required; one of two forms:
//     "position": [x,y,z], "look_at": [x,y,z]
//     or "target": [x,y,z], "elevation_deg": e, "distance": d, "azimuth_deg": a (0)
//        (elevation: angle of the line of sight below horizontal; azimuth 0 puts the sensor on
//         the -y side of the target looking along +y, so world +x is image right; positive
//         azimuth moves the sensor counter-clockwise seen from above)
//     "up": [0,0,1],                    world up (also reported as Scan::up in sensor frame)
//     "roll_deg": 0                     rotation about the line of sight
//   },
//   "sensor": { any SensorModel field (kinect_model.h) by name, e.g. "noise_scale": 1,
//               "jitter_translation": 0, "border": [l,t,r,b] },
//   "lighting": { "direction": [x,y,z] (towards the light; default above and behind the
//                 sensor), "ambient": 0.6, "diffuse": 0.4 },
//   "background": [r,g,b],              colour where rays hit nothing
//   "furniture": [ PRIMITIVE, ... ],    support surfaces, walls, floor: ground-truth label 1
//   "objects": [ {                      object k (1-based) gets label 10 (k + 1)
//       "name": "PRINGLES",             required (database name)
//       "pose": { "position": [x,y,z], "yaw_deg": a | "rotation_deg": [rx,ry,rz] },
//       "primitives": [ PRIMITIVE, ... ] in object coordinates (origin e.g. at the base centre)
//          or the fields of a single PRIMITIVE inline ("type", "size", ...)
//       "in_annotation": true           false for distractors left out of the annotation
//     } or, reusing a model, {
//       "model": "PRINGLES",            resources/objects/PRINGLES.json of the source tree, or a
//                                       path ("objects/x.json", relative to this file's folder)
//       "name": "PRINGLES",             optional: defaults to the model name
//       "position": [x,y,z], "yaw_deg": a | "rotation_deg": [...]   (or "pose": {...})
//       "in_annotation": true
//   } ],
//   Model file: { "name": "PRINGLES", "size": [sx,sy,sz] (informative, m), "known": true|false,
//                 "primitives": [ PRIMITIVE, ... ] } in object coordinates, origin at the base
//                 centre, +z up, front (-y) towards a sensor at azimuth 0.
//   "annotation": ["PRINGLES", ...]     optional; computed when absent: the annotated objects'
//                                       names sorted by the image x of their centroids
// }
//
// PRIMITIVE: { "type": T, ..., "material": MATERIAL, "faces": { FACE: MATERIAL, ... } }
//   "plane":    "point": [x,y,z], "normal": [x,y,z]                 infinite, two-sided
//   "rect":     "position", "size": [sx,sy], orientation            rectangle in local z = 0
//               (or "normal": [x,y,z] instead of an orientation)
//   "box":      "position" (centre), "size": [sx,sy,sz], orientation
//   "cylinder": "position" (centre), "radius", "height", orientation  axis = local z
//   "sphere":   "position" (centre), "radius"
//   orientation: "yaw_deg": a or "rotation_deg": [rx,ry,rz] (R = Rz Ry Rx), default none.
//   FACE (box): "+x" "-x" "+y" "-y" "+z" "-z" or "right" "left" "back" "front" "top" "bottom"
//   (front = -y, the side facing a sensor at azimuth 0); cylinder: "top", "bottom" (caps);
//   "material" covers every face not listed.
//
// MATERIAL: [r,g,b] (solid) or { "texture": "solid" | "checker" | "stripes" | "noise" | "wood" |
//   "patches", "color": [r,g,b] or "colors": [[r,g,b], ...], "period": m, "scale": m,
//   "amplitude": colour units, "axis": "u" | "v", "seed": n, "dropout": 0..1 (probability of
//   missing depth on this surface), "specular": 0..1 }. Texture coordinates are metres on the
//   surface (u around / along, v up on box sides and cylinder mantles).
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <cctype>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>

#include "core/common/error.h"
#include "core/common/json.h"
#include "core/common/math.h"
#include "core/common/rotation.h"
#include "core/common/input_file.h"
#include "core/synth/scene_description.h"
#include "core/synth/virtual_kinect.h"
#include "core/common/build_info.h"

namespace rasor::synth {

namespace {
/// Primitives per scene. The ray caster tests every primitive per pixel (about 2 ms per
/// primitive and 640x480 scan on the build machine), so 1000 bound a scan to ~2 s; the largest
/// scene of the library has 28.
constexpr std::size_t kMaxPrimitives = 1000;
}  // namespace
namespace {

using nlohmann::json;
constexpr float kDeg = kDegToRadF;

using Node = JsonNode;

/// A colour [r, g, b] with components 0..255.
Rgb color(const Node& n) {
  const char* msg = "must be a colour [r, g, b] with components 0..255";
  if (!n.j.is_array() || n.j.size() != 3) n.fail(msg);
  Rgb c;
  for (int i = 0; i < 3; ++i) {
    if (!n.j[i].is_number()) n.fail(msg);
    const double v = n.j[i].get<double>();
    if (!(v >= 0.0 && v <= 255.0)) n.fail(msg);
    c[i] = static_cast<float>(v);
  }
  return c;
}

Eigen::Matrix3f rotationXYZ(const Eigen::Vector3f& deg) {
  return (Eigen::AngleAxisf(deg.z() * kDeg, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(deg.y() * kDeg, Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(deg.x() * kDeg, Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

/// Rotation taking local +z to `n` (deterministic choice of the in-plane axes).
Eigen::Matrix3f frameFromNormal(const Eigen::Vector3f& n) {
  return rotationBetween(Eigen::Vector3f::UnitZ(), n);
}

/// "yaw_deg" or "rotation_deg" (at most one), identity when neither.
Eigen::Matrix3f orientation(const Node& n) {
  if (n.has("yaw_deg") && n.has("rotation_deg")) n.fail("give either yaw_deg or rotation_deg, not both");
  if (n.has("yaw_deg")) return rotationXYZ({0, 0, n["yaw_deg"].number()});
  if (n.has("rotation_deg")) return rotationXYZ(n["rotation_deg"].vec3());
  return Eigen::Matrix3f::Identity();
}

Texture::Kind textureKind(const Node& n) {
  const std::string s = n.string();
  if (s == "solid") return Texture::Kind::Solid;
  if (s == "checker") return Texture::Kind::Checker;
  if (s == "stripes") return Texture::Kind::Stripes;
  if (s == "noise") return Texture::Kind::Noise;
  if (s == "wood") return Texture::Kind::Wood;
  if (s == "patches") return Texture::Kind::Patches;
  n.fail("unknown texture '" + s + "' (allowed: solid, checker, stripes, noise, wood, patches)");
}

Material parseMaterial(const Node& n) {
  Material m;
  if (n.j.is_array()) {
    m.texture.colors = {color(n)};
    return m;
  }
  if (!n.j.is_object()) n.fail("must be a colour [r, g, b] or a material object");
  n.allowKeys({"texture", "color", "colors", "period", "scale", "amplitude", "axis", "seed", "dropout", "specular"});
  Texture& t = m.texture;
  if (n.has("texture")) t.kind = textureKind(n["texture"]);
  if (n.has("color") && n.has("colors")) n.fail("give either color or colors, not both");
  if (n.has("color")) t.colors = {color(n["color"])};
  if (n.has("colors")) {
    const Node c = n["colors"];
    if (!c.j.is_array() || c.j.empty()) c.fail("must be a non-empty array of colours");
    t.colors.clear();
    for (std::size_t i = 0; i < c.j.size(); ++i) t.colors.push_back(color(c.at(i)));
  }
  if (!n.has("color") && !n.has("colors")) n.fail("needs color or colors");
  if ((t.kind == Texture::Kind::Checker || t.kind == Texture::Kind::Stripes || t.kind == Texture::Kind::Patches) &&
      t.colors.size() < 2)
    n.fail("texture needs at least 2 colors");
  if (n.has("period")) t.period = n["period"].positive();
  if (n.has("scale")) t.scale = n["scale"].positive();
  if (n.has("amplitude")) t.amplitude = n["amplitude"].number(0.f, 255.f);
  if (n.has("axis")) {
    const std::string a = n["axis"].string();
    if (a != "u" && a != "v") n["axis"].fail("must be \"u\" or \"v\"");
    t.axis = a == "u" ? 0 : 1;
  }
  if (n.has("seed")) t.seed = static_cast<std::uint32_t>(n["seed"].integer(0, 0xffffffffll));
  if (n.has("dropout")) m.dropout = n["dropout"].number(0.f, 1.f);
  if (n.has("specular")) m.specular = n["specular"].number(0.f, 1.f);
  return m;
}

int faceIndex(const Node& n, const std::string& key, Primitive::Kind kind) {
  if (kind == Primitive::Kind::Box) {
    static const std::pair<const char*, int> names[] = {{"+x", kPosX}, {"-x", kNegX}, {"+y", kPosY}, {"-y", kNegY},
                                                        {"+z", kPosZ}, {"-z", kNegZ}, {"right", kPosX}, {"left", kNegX},
                                                        {"back", kPosY}, {"front", kNegY}, {"top", kPosZ}, {"bottom", kNegZ}};
    for (const auto& [name, idx] : names)
      if (key == name) return idx;
    n.fail("unknown box face '" + key + "' (allowed: +x -x +y -y +z -z right left back front top bottom)");
  }
  if (kind == Primitive::Kind::Cylinder) {
    if (key == "top" || key == "+z") return kPosZ;
    if (key == "bottom" || key == "-z") return kNegZ;
    if (key == "side") return 0;
    n.fail("unknown cylinder face '" + key + "' (allowed: top, bottom, side)");
  }
  n.fail("only boxes and cylinders have faces");
}

struct Pose {
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f position{0, 0, 0};
};

Primitive parsePrimitive(const Node& n, const Pose& pose, std::uint32_t label, int object, SceneDescription& d,
                         std::initializer_list<const char*> extra_keys = {}) {
  n.requireObject();
  const std::string type = n["type"].string();
  Primitive p;
  p.label = label;
  p.object = object;
  std::vector<const char*> keys{"type", "material", "faces", "name"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  auto allow = [&](std::initializer_list<const char*> more) {
    std::vector<const char*> all = keys;
    all.insert(all.end(), more.begin(), more.end());
    n.allowKeys(all, type);
  };
  Eigen::Matrix3f local_rot = Eigen::Matrix3f::Identity();
  Eigen::Vector3f local_pos{0, 0, 0};
  auto position = [&] { return n["position"].vec3(); };
  if (type == "plane") {
    allow({"point", "normal"});
    p.kind = Primitive::Kind::Plane;
    local_pos = n["point"].vec3();
    local_rot = frameFromNormal(n["normal"].direction());
  } else if (type == "rect") {
    allow({"position", "size", "yaw_deg", "rotation_deg", "normal"});
    p.kind = Primitive::Kind::Rect;
    local_pos = position();
    const auto s = n["size"].numbers(2, true, " [sx, sy] in m");
    p.half = Eigen::Vector3f(s[0] / 2, s[1] / 2, 0);
    if (n.has("normal") && (n.has("yaw_deg") || n.has("rotation_deg"))) n.fail("give either normal or an orientation, not both");
    local_rot = n.has("normal") ? frameFromNormal(n["normal"].direction()) : orientation(n);
  } else if (type == "box") {
    allow({"position", "size", "yaw_deg", "rotation_deg"});
    p.kind = Primitive::Kind::Box;
    local_pos = position();
    const auto s = n["size"].numbers(3, true, " [sx, sy, sz] in m");
    p.half = Eigen::Vector3f(s[0] / 2, s[1] / 2, s[2] / 2);
    local_rot = orientation(n);
  } else if (type == "cylinder") {
    allow({"position", "radius", "height", "yaw_deg", "rotation_deg"});
    p.kind = Primitive::Kind::Cylinder;
    local_pos = position();
    const float r = n["radius"].positive(), h = n["height"].positive();
    p.half = Eigen::Vector3f(r, r, h / 2);
    local_rot = orientation(n);
  } else if (type == "sphere") {
    allow({"position", "radius"});
    p.kind = Primitive::Kind::Sphere;
    local_pos = position();
    const float r = n["radius"].positive();
    p.half = Eigen::Vector3f(r, r, r);
  } else {
    n["type"].fail("unknown primitive type '" + type + "' (allowed: plane, rect, box, cylinder, sphere)");
  }
  p.rotation = pose.rotation * local_rot;
  p.origin = pose.rotation * local_pos + pose.position;

  int base = static_cast<int>(d.materials.size());
  if (n.has("material")) {
    d.materials.push_back(parseMaterial(n["material"]));
  } else {
    Material grey;
    d.materials.push_back(grey);
  }
  p.material.fill(base);
  if (n.has("faces")) {
    const Node f = n["faces"];
    f.requireObject();
    for (auto it = f.j.begin(); it != f.j.end(); ++it) {
      if (it.key() == "comment") continue;
      const Node fn{it.value(), f.join(it.key()), n.source};
      const int idx = faceIndex(fn, it.key(), p.kind);
      d.materials.push_back(parseMaterial(fn));
      p.material[static_cast<std::size_t>(idx)] = static_cast<int>(d.materials.size()) - 1;
    }
  }
  p.finalize();
  return p;
}

CameraPose parseCamera(const Node& n) {
  n.allowKeys({"position", "look_at", "target", "elevation_deg", "azimuth_deg", "distance", "up", "roll_deg"});
  CameraPose c;
  c.world_up = n.has("up") ? n["up"].direction() : Eigen::Vector3f(0, 0, 1);
  const bool explicit_form = n.has("position") || n.has("look_at");
  const bool orbit_form = n.has("target") || n.has("elevation_deg") || n.has("distance") || n.has("azimuth_deg");
  if (explicit_form && orbit_form)
    n.fail("give either position + look_at or target + elevation_deg + distance (+ azimuth_deg), not both");
  Eigen::Vector3f target;
  if (explicit_form) {
    c.position = n["position"].vec3();
    target = n["look_at"].vec3();
  } else if (orbit_form) {
    target = n["target"].vec3();
    const float el = n["elevation_deg"].number(-89.f, 89.f) * kDeg;
    const float az = n.has("azimuth_deg") ? n["azimuth_deg"].number() * kDeg : 0.f;
    const float dist = n["distance"].positive();
    // Horizontal reference axes: e_y is world +y made horizontal (or +x if up is along y).
    Eigen::Vector3f ey = Eigen::Vector3f::UnitY() - c.world_up * c.world_up.y();
    if (ey.norm() < 1e-3f) ey = Eigen::Vector3f::UnitX() - c.world_up * c.world_up.x();
    ey.normalize();
    const Eigen::Vector3f ex = ey.cross(c.world_up);
    const Eigen::Vector3f horizontal = std::sin(az) * ex - std::cos(az) * ey;
    c.position = target + dist * (std::cos(el) * horizontal + std::sin(el) * c.world_up);
  } else {
    n.fail("needs position + look_at or target + elevation_deg + distance");
  }
  Eigen::Vector3f f = target - c.position;
  if (f.norm() < 1e-6f) n.fail("position and look_at coincide");
  f.normalize();
  Eigen::Vector3f r = f.cross(c.world_up);
  if (r.norm() < 1e-4f) n.fail("line of sight is parallel to up; the image orientation is undefined");
  r.normalize();
  Eigen::Vector3f down = f.cross(r);
  if (n.has("roll_deg")) {
    const Eigen::AngleAxisf roll(n["roll_deg"].number() * kDeg, f);
    r = roll * r;
    down = roll * down;
  }
  c.rotation.col(0) = r;
  c.rotation.col(1) = down;
  c.rotation.col(2) = f;
  return c;
}

void parseSensor(const Node& n, SensorModel& s) {
  n.allowKeys({"width", "height", "fx", "fy", "cx", "cy", "min_range", "max_range", "baseline", "disparity_focal",
               "subpixel", "depth_unit", "noise_scale", "correlated_fraction", "correlation_px", "lateral_sigma_px",
               "grazing_start_deg", "grazing_full_deg", "edge_dropout", "edge_jump", "colour_noise",
               "jitter_translation", "jitter_rotation_deg", "border"});
  auto num = [&](const char* k, float& v, float lo, float hi) {
    if (n.has(k)) v = n[k].number(lo, hi);
  };
  if (n.has("width")) s.width = static_cast<int>(n["width"].integer(8, 4096));
  if (n.has("height")) s.height = static_cast<int>(n["height"].integer(8, 4096));
  num("fx", s.fx, 1.f, 1e5f);
  num("fy", s.fy, 1.f, 1e5f);
  num("cx", s.cx, -1e5f, 1e5f);
  num("cy", s.cy, -1e5f, 1e5f);
  num("min_range", s.min_range, 0.f, 100.f);
  num("max_range", s.max_range, 0.f, 100.f);
  if (s.max_range <= s.min_range) n.fail("max_range must be greater than min_range");
  num("baseline", s.baseline, 0.f, 1.f);
  num("disparity_focal", s.disparity_focal, 1.f, 1e5f);
  num("subpixel", s.subpixel, 1.f, 1024.f);
  num("depth_unit", s.depth_unit, 0.f, 0.1f);
  num("noise_scale", s.noise_scale, 0.f, 100.f);
  num("correlated_fraction", s.correlated_fraction, 0.f, 1.f);
  num("correlation_px", s.correlation_px, 1.f, 1000.f);
  num("lateral_sigma_px", s.lateral_sigma_px, 0.f, 10.f);
  num("grazing_start_deg", s.grazing_start_deg, 0.f, 90.f);
  num("grazing_full_deg", s.grazing_full_deg, 0.f, 90.f);
  if (s.grazing_full_deg <= s.grazing_start_deg) n.fail("grazing_full_deg must be greater than grazing_start_deg");
  num("edge_dropout", s.edge_dropout, 0.f, 1.f);
  num("edge_jump", s.edge_jump, 1e-4f, 10.f);
  num("colour_noise", s.colour_noise, 0.f, 100.f);
  num("jitter_translation", s.jitter_translation, 0.f, 1.f);
  num("jitter_rotation_deg", s.jitter_rotation_deg, 0.f, 10.f);
  if (n.has("border")) {
    const Node b = n["border"];
    const char* msg = "must be 4 non-negative integers [left, top, right, bottom] in px";
    if (!b.j.is_array() || b.j.size() != 4) b.fail(msg);
    for (std::size_t i = 0; i < 4; ++i) {
      if (!b.j[i].is_number_integer() || b.j[i].get<long long>() < 0 || b.j[i].get<long long>() > 4096) b.fail(msg);
      s.border[i] = b.j[i].get<int>();
    }
  }
}

/// A bare name (letters, digits, '-', '_') is a model of the source tree's resources/objects;
/// anything else is a file path relative to the directory of the scene description and must
/// stay inside it (no absolute path, no ".."): a description cannot make RASOR open any file.
std::string resolveModelPath(const Node& n, const std::string& scene_source) {
  const std::string model = n.string();
  if (model.empty()) n.fail("must not be empty");
  const bool bare = std::all_of(model.begin(), model.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; });
  if (bare) return objectModelPath(model);
  const std::filesystem::path rel(model);
  const bool escapes = rel.is_absolute() || std::any_of(rel.begin(), rel.end(), [](const std::filesystem::path& c) { return c == ".."; });
  if (escapes) n.fail("'" + model.substr(0, 80) + "' must be a model name or a path inside the scene description's folder");
  const auto slash = scene_source.find_last_of('/');
  return slash == std::string::npos ? model : scene_source.substr(0, slash + 1) + model;
}

}  // namespace

std::string objectModelPath(const std::string& name) { return rasor::resourceRoot() + "/resources/objects/" + name + ".json"; }

float imageX(const SceneDescription& d, const Eigen::Vector3f& world_point) {
  const Eigen::Vector3f c = d.camera.rotation.transpose() * (world_point - d.camera.position);
  if (c.z() <= 1e-6f) return std::numeric_limits<float>::quiet_NaN();
  return d.sensor.fx * c.x() / c.z() + d.sensor.cx;
}

bool isSceneDescription(const nlohmann::json& j) { return j.is_object() && j.contains("camera") && j["camera"].is_object(); }

std::shared_ptr<const SceneDescription> parseSceneDescription(const nlohmann::json& j, const std::string& source) {
  auto d = std::make_shared<SceneDescription>();
  d->source = source;
  const Node root{j, "", source};
  if (!j.is_object()) root.fail("a scene description must be a JSON object");
  root.allowKeys({"name", "group", "seed", "camera", "sensor", "lighting", "background", "furniture", "objects", "annotation"});
  d->name = root["name"].string();
  if (d->name.empty()) root["name"].fail("must not be empty");
  if (root.has("group")) d->group = root["group"].string();
  if (root.has("seed")) d->seed = static_cast<std::uint32_t>(root["seed"].integer(0, 0xffffffffll));
  d->camera = parseCamera(root["camera"]);
  if (root.has("sensor")) parseSensor(root["sensor"], d->sensor);

  // Default light: from above, a little towards the sensor, so faces turned to it are brighter.
  const Eigen::Vector3f back = -d->camera.rotation.col(2);
  d->lighting.direction = (d->camera.world_up + 0.5f * back).normalized();
  if (root.has("lighting")) {
    const Node l = root["lighting"];
    l.allowKeys({"direction", "ambient", "diffuse"});
    if (l.has("direction")) d->lighting.direction = l["direction"].direction();
    if (l.has("ambient")) d->lighting.ambient = l["ambient"].number(0.f, 2.f);
    if (l.has("diffuse")) d->lighting.diffuse = l["diffuse"].number(0.f, 2.f);
  }
  if (root.has("background")) d->background = color(root["background"]);

  if (root.has("furniture")) {
    const Node f = root["furniture"];
    f.requireArray();
    if (f.j.size() > kMaxPrimitives) f.fail("has " + std::to_string(f.j.size()) + " entries, at most " + std::to_string(kMaxPrimitives) + " primitives per scene");
    for (std::size_t i = 0; i < f.j.size(); ++i) d->primitives.push_back(parsePrimitive(f.at(i), Pose{}, 1, 0, *d));
  }
  if (root.has("objects")) {
    const Node objs = root["objects"];
    objs.requireArray();
    if (objs.j.size() > kMaxPrimitives) objs.fail("has " + std::to_string(objs.j.size()) + " entries, at most " + std::to_string(kMaxPrimitives) + " primitives per scene");
    for (std::size_t i = 0; i < objs.j.size(); ++i) {
      const Node o = objs.at(i);
      o.requireObject();
      const int k = static_cast<int>(i) + 1;
      const auto label = static_cast<std::uint32_t>(10 * (k + 1));
      ObjectInfo info;
      info.name = o.has("name") || !o.has("model") ? o["name"].string() : o["model"].string();
      // A model given as a path is named after its file: resources/objects/MUG.json -> MUG.
      if (!o.has("name")) {
        const auto slash = info.name.find_last_of('/');
        if (slash != std::string::npos) info.name = info.name.substr(slash + 1);
        if (info.name.size() > 5 && info.name.compare(info.name.size() - 5, 5, ".json") == 0) info.name.resize(info.name.size() - 5);
      }
      if (info.name.empty()) o["name"].fail("must not be empty");
      if (o.has("in_annotation")) info.in_annotation = o["in_annotation"].boolean();
      Pose pose;
      if (o.has("pose")) {
        const Node p = o["pose"];
        p.allowKeys({"position", "yaw_deg", "rotation_deg"});
        if (p.has("position")) pose.position = p["position"].vec3();
        pose.rotation = orientation(p);
      }
      const std::size_t first = d->primitives.size();
      if (o.has("model")) {
        // A reusable model from resources/objects (or a file): pose keys may sit in the object.
        o.allowKeys({"name", "model", "pose", "position", "yaw_deg", "rotation_deg", "in_annotation"});
        if (o.has("pose") && (o.has("position") || o.has("yaw_deg") || o.has("rotation_deg")))
          o.fail("give the pose either in \"pose\" or as position / yaw_deg / rotation_deg, not both");
        if (!o.has("pose")) {
          if (o.has("position")) pose.position = o["position"].vec3();
          pose.rotation = orientation(o);
        }
        const std::string model_path = resolveModelPath(o["model"], source);
        json model;
        try {
          model = readJsonFile(model_path);
        } catch (const rasor::Error& e) {
          o["model"].fail(e.what());  // names the description and the key, then the model file
        }
        const Node m{model, "", model_path};
        m.allowKeys({"name", "size", "known", "primitives"}, "object model");
        const Node prims = m["primitives"];
        if (!prims.j.is_array() || prims.j.empty()) prims.fail("must be a non-empty array of primitives");
        for (std::size_t q = 0; q < prims.j.size(); ++q) d->primitives.push_back(parsePrimitive(prims.at(q), pose, label, k, *d));
      } else if (o.has("primitives")) {
        o.allowKeys({"name", "pose", "primitives", "in_annotation"});
        const Node prims = o["primitives"];
        if (!prims.j.is_array() || prims.j.empty()) prims.fail("must be a non-empty array of primitives");
        for (std::size_t q = 0; q < prims.j.size(); ++q) d->primitives.push_back(parsePrimitive(prims.at(q), pose, label, k, *d));
      } else if (o.has("type")) {
        // A single-primitive object: the primitive's fields sit in the object itself.
        d->primitives.push_back(parsePrimitive(o, pose, label, k, *d, {"pose", "in_annotation"}));
      } else {
        o.fail("needs primitives (or the fields of one primitive: type, size, ...)");
      }
      info.centroid = Eigen::Vector3f::Zero();
      for (std::size_t q = first; q < d->primitives.size(); ++q) info.centroid += d->primitives[q].origin;
      info.centroid /= static_cast<float>(d->primitives.size() - first);
      d->objects.push_back(info);
    }
  }

  if (d->primitives.size() > kMaxPrimitives)
    root.fail("too many primitives (" + std::to_string(d->primitives.size()) + ", at most " + std::to_string(kMaxPrimitives) + ")");

  if (root.has("annotation")) {
    const Node a = root["annotation"];
    a.requireArray();
    for (std::size_t i = 0; i < a.j.size(); ++i) {
      const std::string name = a.at(i).string();
      if (std::none_of(d->objects.begin(), d->objects.end(), [&](const ObjectInfo& o) { return o.name == name; }))
        a.at(i).fail("'" + name + "' is not the name of an object in this scene");
      d->annotation.push_back(name);
    }
  } else {
    std::vector<std::pair<float, std::size_t>> order;
    for (std::size_t k = 0; k < d->objects.size(); ++k) {
      if (!d->objects[k].in_annotation) continue;
      const float x = imageX(*d, d->objects[k].centroid);
      order.emplace_back(std::isfinite(x) ? x : std::numeric_limits<float>::max(), k);
    }
    std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [x, k] : order) d->annotation.push_back(d->objects[k].name);
  }
  return d;
}

std::shared_ptr<const SceneDescription> loadSceneDescription(const std::string& path) {
  const json j = readJsonFile(path);
  if (!isSceneDescription(j)) throw FormatError(path, "camera", "is missing: not a scene description");
  return parseSceneDescription(j, path);
}

std::string sceneName(const SceneDescription& d) { return d.name; }
std::string sceneGroup(const SceneDescription& d) { return d.group; }
std::vector<std::string> sceneAnnotation(const SceneDescription& d) { return d.annotation; }
std::uint32_t sceneSeed(const SceneDescription& d) { return d.seed; }

}  // namespace rasor::synth
