#pragma once
/// Known-answer scenes with furniture panels (core/segmentation/furniture_panels.h), rendered by
/// the virtual Kinect: an open drawer whose sides are panels, and a book standing on a table,
/// which is nearly one plane too but shorter than a panel.
#include "core/common/json.h"
#include "core/io/scan.h"
#include "core/segmentation/segmentation.h"
#include "common/table_scene.h"
#include "core/synth/virtual_kinect.h"

namespace rasor::test {

/// An open drawer (bottom, two sides, front; a cabinet behind) with a box and a can inside, seen
/// from above at 50 deg: the sides are upright planes reaching down to the drawer's bottom.
inline const char* kDrawer = R"({
  "name": "grouping-drawer", "group": "tests", "seed": 8,
  "camera": {"target": [0.0, 0.0, 0.5], "elevation_deg": 50, "azimuth_deg": 0, "distance": 0.95, "up": [0, 0, 1]},
  "furniture": [
    {"name": "floor", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": [140, 138, 132]},
    {"name": "cabinet", "type": "box", "position": [0, 0.55, 0.45], "size": [0.9, 0.6, 0.9], "material": [200, 190, 170]},
    {"name": "drawer bottom", "type": "box", "position": [0, 0.0, 0.44], "size": [0.7, 0.5, 0.02], "material": [185, 175, 155]},
    {"name": "drawer side", "type": "box", "position": [-0.345, 0.0, 0.52], "size": [0.015, 0.5, 0.14], "material": [185, 175, 155]},
    {"name": "drawer side", "type": "box", "position": [0.345, 0.0, 0.52], "size": [0.015, 0.5, 0.14], "material": [185, 175, 155]},
    {"name": "drawer front", "type": "box", "position": [0, -0.26, 0.53], "size": [0.78, 0.02, 0.2], "material": [200, 190, 170]}
  ],
  "objects": [
    {"name": "BOX", "pose": {"position": [-0.15, 0.05, 0.45], "yaw_deg": 15},
     "primitives": [{"type": "box", "position": [0, 0, 0.05], "size": [0.12, 0.08, 0.10], "material": [40, 110, 190]}]},
    {"name": "CAN", "pose": {"position": [0.15, 0.05, 0.45], "yaw_deg": 0},
     "primitives": [{"type": "cylinder", "position": [0, 0, 0.06], "radius": 0.035, "height": 0.12, "material": [190, 50, 40]}]}
  ]
})";

/// A book (22 x 24 cm, 2.5 cm thick) standing upright on the test table next to a can: nearly
/// one upright plane on the support, like a panel, but shorter than one.
inline Scan standingBookScan(const char* source) {
  return renderOnTable("standing-book", R"([
      {"name": "BOOK", "pose": {"position": [-0.08, 0.05, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.12], "size": [0.22, 0.025, 0.24], "material": [150, 40, 60]}]},
      {"name": "CAN", "pose": {"position": [0.15, -0.05, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "cylinder", "position": [0, 0, 0.06], "radius": 0.035, "height": 0.12, "material": [40, 150, 60]}]}])",
                       source, 7);
}

/// A bar (36 x 7 cm, 1.2 cm thick) standing on its long edge on the test table next to a can:
/// nearly one upright plane on the support and longer than a panel, but a band, not a surface.
inline Scan standingBarScan(const char* source) {
  return renderOnTable("standing-bar", R"([
      {"name": "BAR", "pose": {"position": [-0.05, 0.05, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "box", "position": [0, 0, 0.035], "size": [0.36, 0.012, 0.07], "material": [60, 90, 170]}]},
      {"name": "CAN", "pose": {"position": [0.2, -0.08, 0.75], "yaw_deg": 0},
       "primitives": [{"type": "cylinder", "position": [0, 0, 0.06], "radius": 0.035, "height": 0.12, "material": [40, 150, 60]}]}])",
                       source, 7);
}

/// One scan of a scene description (index 0, noise seed 7).
inline Scan renderScene(const char* json, const char* source) {
  return synth::renderScan(*synth::parseSceneDescription(parseJson(json, source), source), 0, 7);
}

/// Object candidates of a segmentation.
inline int objectCount(const Segmentation& s) {
  int n = 0;
  for (const auto& seg : s.segments) n += seg.kind == SegmentKind::Object;
  return n;
}

}  // namespace rasor::test
