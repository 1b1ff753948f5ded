#pragma once
/// Scenes: a folder with scene.json and its scans, a bare .pcd/.ply, or a scene description that
/// the virtual Kinect renders on demand.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/io/scan.h"

namespace rasor {

/// A scene whose scans are rendered on demand rather than read from files: a scene description
/// of the virtual Kinect. core/synth sits above io, so io knows only this interface and the
/// reader synth registers (registerSceneDescriptionReader).
class SceneRenderer {
 public:
  virtual ~SceneRenderer() = default;
  /// Scan number `index` of the scene; the same (index, seed) always gives identical bytes.
  virtual Scan render(int index, std::uint32_t seed) const = 0;
};

struct Scene {
  std::string name;
  std::string group;
  /// Folder of scene.json, the scan file, or the description file.
  std::string path;
  /// Object names left to right from the sensor's point of view.
  std::vector<std::string> annotation;
  Eigen::Vector3f up{0.f, -1.f, 0.f};
  bool up_known = false;
  /// Scan files (absolute or relative to `path`'s folder) for recorded scenes.
  std::vector<std::string> scan_files;
  /// Ground-truth object names by object id.
  std::map<std::uint32_t, std::string> object_names;
  /// Set for scenes rendered by the virtual Kinect.
  std::shared_ptr<const SceneRenderer> description;
  int synthetic_scans = 0;
  std::uint32_t seed = 1;

  std::size_t scanCount() const { return description ? static_cast<std::size_t>(synthetic_scans) : scan_files.size(); }
  /// Loads (or renders) scan i; scene-level up vector and object names are applied.
  Scan scan(std::size_t i) const;
  /// Absolute path of scan file i (recorded scenes only).
  std::string scanPath(std::size_t i) const;
};

/// Reads a scene description: returns false when `j` is none; else fills `scene`'s name, group,
/// annotation, seed and description, or throws FormatError / ParameterError naming `path`.
using SceneDescriptionReader = bool (*)(const nlohmann::json& j, const std::string& path, Scene& scene);
/// Called once by core/synth (a static initializer) so that openScene opens scene descriptions.
void registerSceneDescriptionReader(SceneDescriptionReader reader);

/// Opens a scene folder (scene.json; a folder without one lists its .pcd files), a scene.json, a
/// scene description .json, or a single .pcd/.ply. Errors name the file and field.
Scene openScene(const std::string& path, int synthetic_scans = 1);

/// Writes scene.json into `folder` atomically (temporary file + rename).
void saveSceneJson(const Scene& scene, const std::string& folder);

/// Writes every scan of a (synthetic) scene as scan_NNN.pcd plus scene.json into `folder`.
/// Returns the written scene. Calls `on_scan(i, n)` after each scan when given.
Scene writeScene(const Scene& scene, const std::string& folder, void (*on_scan)(std::size_t, std::size_t) = nullptr);

}  // namespace rasor
