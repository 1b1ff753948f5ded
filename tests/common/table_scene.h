#pragma once
/// The known-answer scene most algorithm tests start from: a grey table (1.2 x 0.8 m, top at
/// 0.75 m) seen by the virtual Kinect from 1 m at 40 deg elevation, with the test's objects (and
/// any extra furniture) on it. Ground truth comes from the virtual Kinect.
#include <cstdint>
#include <string>

#include "core/common/json.h"
#include "core/io/scan.h"
#include "core/synth/virtual_kinect.h"

namespace rasor::test {

/// The camera of renderOnTable unless a test needs another view.
inline const char* kTableCamera =
    R"({"target": [0.0, 0.0, 0.78], "elevation_deg": 40, "azimuth_deg": 0, "distance": 1.0, "up": [0, 0, 1]})";

/// `objects`: a JSON array of scene objects; `furniture`: JSON objects to add after the table
/// (comma-separated, empty for none); `camera`: the scene's camera object; `source` names the
/// test in parse errors.
inline Scan renderOnTable(const std::string& name, const std::string& objects, const std::string& source,
                          std::uint32_t seed = 3, const std::string& furniture = "",
                          const std::string& camera = kTableCamera) {
  const nlohmann::json scene = parseJson(R"({
    "name": ")" + name + R"(", "group": "tests", "seed": 3,
    "camera": )" + camera + R"(,
    "furniture": [
      {"name": "table top", "type": "box", "position": [0.0, 0.05, 0.735], "size": [1.2, 0.8, 0.03], "material": [150, 150, 150]})" +
                                         (furniture.empty() ? "" : ", " + furniture) + R"(
    ],
    "objects": )" + objects + "}", source);
  return synth::renderScan(*synth::parseSceneDescription(scene, source), 0, seed);
}

}  // namespace rasor::test
