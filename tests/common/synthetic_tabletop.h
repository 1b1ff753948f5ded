#pragma once
/// A small synthetic tabletop for GUI tests with a known answer: a table plane and three boxes
/// in a row, 6 cm apart. With the euclidean defaults (1 cm voxels, plane removal) a cluster
/// tolerance of 2 cm finds the 3 boxes; 10 cm joins them into 1 object.
#include <cmath>
#include <cstdint>

#include "core/io/scan.h"

namespace rasor::test {

/// Gap between neighbouring boxes (m).
constexpr float kTabletopBoxGap = 0.06f;

/// Unorganized scan in the sensor frame (y down, z forward), with ground truth (table 1, boxes
/// 20/30/40 = objects 1..3) and a known up vector. Surfaces are sampled every `step` metres
/// (5 mm: ~29k points; 2 mm: ~180k points, for tests that need a slower segmentation).
inline Scan syntheticTabletop(float step = 0.005f) {
  Scan scan;
  Cloud& c = *scan.cloud;
  auto add = [&](float x, float y, float z, std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint32_t label) {
    PointT p;
    p.x = x;
    p.y = y;
    p.z = z;
    p.r = r;
    p.g = g;
    p.b = b;
    p.a = 255;
    c.push_back(p);
    scan.gt_labels.push_back(label);
  };
  const float table_y = 0.25f;
  // Table top: 0.9 m x 0.6 m, with a faint wood grain so the RGB view is not flat.
  const int nx = static_cast<int>(std::lround(0.9f / step)), nz = static_cast<int>(std::lround(0.6f / step));
  for (int i = 0; i <= nx; ++i)
    for (int k = 0; k <= nz; ++k) {
      const float x = -0.45f + i * step, z = 0.7f + k * step;
      const auto shade = static_cast<std::uint8_t>(130 + 20 * std::sin(40.f * x));
      add(x, table_y, z, shade, static_cast<std::uint8_t>(shade * 0.75f), static_cast<std::uint8_t>(shade * 0.5f), 1);
    }
  // Boxes: 10 cm cubes standing on the table.
  const float size = 0.10f;
  const std::uint8_t colours[3][3] = {{170, 80, 70}, {80, 150, 90}, {80, 90, 170}};
  for (int b = 0; b < 3; ++b) {
    const float x0 = (b - 1) * (size + kTabletopBoxGap) - size / 2, y0 = table_y - size, z0 = 0.95f;
    const int n = static_cast<int>(std::lround(size / step));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        for (int k = 0; k <= n; ++k) {
          const bool surface = i == 0 || i == n || j == 0 || j == n || k == 0 || k == n;
          if (!surface) continue;
          add(x0 + i * step, y0 + j * step, z0 + k * step, colours[b][0], colours[b][1], colours[b][2],
              static_cast<std::uint32_t>(20 + 10 * b));
        }
  }
  c.width = static_cast<std::uint32_t>(c.size());
  c.height = 1;
  c.is_dense = true;
  scan.up = Eigen::Vector3f(0.f, -1.f, 0.f);
  scan.up_known = true;
  scan.object_names = {{1, "red box"}, {2, "green box"}, {3, "blue box"}};
  scan.source = "synthetic tabletop";
  return scan;
}

}  // namespace rasor::test
