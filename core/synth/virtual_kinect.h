#pragma once
/// The virtual Kinect: a deterministic ray caster over analytic primitives that produces
/// organized 640x480 XYZRGBA scans with Kinect v1 noise and per-point ground truth.
/// The scene description format is documented at the top of scene_parser.cpp; the sensor and
/// noise model (and its literature) in kinect_model.h.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/io/scan.h"

namespace rasor::synth {

/// A parsed scene description (scenes/<group>/<scene>.json). Opaque to callers outside synth/.
struct SceneDescription;

/// True when the JSON document is a scene description (it has a "camera" object).
bool isSceneDescription(const nlohmann::json& j);

/// Parses and validates a description; FormatError / ParameterError name `source` and the field.
std::shared_ptr<const SceneDescription> parseSceneDescription(const nlohmann::json& j, const std::string& source);

/// File of the named object model among the installed or source resources (resourceRoot()/resources/objects/NAME.json).
std::string objectModelPath(const std::string& name);

/// Reads and parses a description file.
std::shared_ptr<const SceneDescription> loadSceneDescription(const std::string& path);

/// Scene metadata.
std::string sceneName(const SceneDescription& d);
std::string sceneGroup(const SceneDescription& d);
/// Object names left to right from the sensor's point of view (the annotation).
std::vector<std::string> sceneAnnotation(const SceneDescription& d);
/// Seed from the description (default 1).
std::uint32_t sceneSeed(const SceneDescription& d);

/// Renders scan number `scan_index` of the scene: sensor noise and a small sensor jitter are
/// drawn from (seed, scan_index), so the same arguments always give identical bytes.
/// Ground truth follows the mOSD convention (1 = support/furniture, 10*(k+1) = object k, k >= 1),
/// `object_names` maps object ids (see objectIdFromLabel) to names, `up` is set and known.
Scan renderScan(const SceneDescription& d, int scan_index, std::uint32_t seed);

}  // namespace rasor::synth
