#pragma once
/// Virtual turntable (training data for recognition): one object on a small round support, the
/// sensor fixed, the object turned about its vertical axis in steps at several sensor elevations.
/// Same virtual Kinect and noise model as the scene library.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/scan.h"

namespace rasor::synth {

struct TurntableOptions {
  float step_deg = 3.f;  ///< rotation step about the vertical axis (deg); 360 / step views per elevation
  std::vector<float> elevations_deg{20, 25, 30, 35, 40, 45};  ///< sensor elevation above horizontal (deg)
  float distance = 1.0f;  ///< sensor to turntable-centre distance (m), a typical tabletop range
  std::uint32_t seed = 1;  ///< noise seed; view i draws its noise from (seed, i)
};

/// One view: phi = object rotation (deg, [0, 360)), theta = sensor elevation (deg).
struct TurntableView {
  int index = 0;
  float phi_deg = 0.f;
  float theta_deg = 0.f;
  std::string file;  ///< PCD file name inside the output folder
};

/// All views, elevation-major (every phi at the first elevation, then the next). Throws
/// ParameterError when step_deg does not divide 360 or the options are out of range.
std::vector<TurntableView> turntableViews(const TurntableOptions& o);

/// Scene description JSON of one view (object model `object`, see objectModelPath or a path).
nlohmann::json turntableScene(const std::string& object, const TurntableView& v, const TurntableOptions& o);

/// Renders one labelled view (object = ground-truth object 1, support = label 1).
Scan renderTurntableView(const std::string& object, const TurntableView& v, const TurntableOptions& o);

/// Renders every view into `folder` (created) as view_NNNN.pcd plus views.json (object, options
/// and per view index, file, phi_deg, theta_deg). on_view(i, n) reports progress.
std::vector<TurntableView> writeTurntable(const std::string& object, const std::string& folder, const TurntableOptions& o,
                                          void (*on_view)(std::size_t, std::size_t) = nullptr);

}  // namespace rasor::synth
