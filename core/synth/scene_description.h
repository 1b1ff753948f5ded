#pragma once
/// The parsed form of a scene description (see scene_parser.cpp for the JSON format). Internal
/// to synth/ and its tests; everything is in world coordinates (m), ready to render.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/synth/kinect_model.h"
#include "core/synth/primitives.h"
#include "core/synth/texture.h"

namespace rasor::synth {

/// Nominal sensor pose (before per-scan jitter).
struct CameraPose {
  Eigen::Vector3f position{0, 0, 0};
  /// Sensor-to-world rotation; columns are the sensor's x (right), y (down), z (forward) axes.
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  /// World up (unit), used for Scan::up.
  Eigen::Vector3f world_up{0, 0, 1};
};

struct Lighting {
  Eigen::Vector3f direction{0, 0, 1};  ///< unit vector towards the light (world)
  float ambient = 0.6f;
  float diffuse = 0.4f;
};

struct ObjectInfo {
  std::string name;
  /// Mean of the object's primitive centres (world), used for the left-to-right annotation.
  Eigen::Vector3f centroid{0, 0, 0};
  bool in_annotation = true;
};

struct SceneDescription {
  std::string source;
  std::string name;
  std::string group;
  std::uint32_t seed = 1;
  CameraPose camera;
  SensorModel sensor;
  Lighting lighting;
  Rgb background{110, 110, 110};  ///< colour of rays that hit nothing
  std::vector<Material> materials;
  std::vector<Primitive> primitives;
  /// objects[k - 1] is object k (ground-truth label 10 (k + 1)).
  std::vector<ObjectInfo> objects;
  /// Object names left to right as seen from the nominal camera pose.
  std::vector<std::string> annotation;
};

/// Image x (px) of a world point seen from the nominal camera; NaN when behind the sensor.
float imageX(const SceneDescription& d, const Eigen::Vector3f& world_point);

}  // namespace rasor::synth
