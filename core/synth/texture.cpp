#include "core/synth/texture.h"

#include <cmath>

#include "core/synth/random.h"

namespace rasor::synth {
namespace {

/// One mix per lattice point: textures evaluate many of them per pixel.
inline std::uint64_t latticeHash(std::int64_t ix, std::int64_t iy, std::uint32_t seed) {
  return mix64(static_cast<std::uint64_t>(ix) * 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(iy) * 0xc2b2ae3d27d4eb4full ^
               (static_cast<std::uint64_t>(seed) << 32 | 0x7e57u));
}

inline float latticeValue(std::int64_t ix, std::int64_t iy, std::uint32_t seed) {
  return 2.f * unitFloat(latticeHash(ix, iy, seed)) - 1.f;
}

inline float smooth(float t) { return t * t * (3.f - 2.f * t); }

/// floor() as integer without the libm call (no SSE4.1 rounding instruction in the baseline ISA).
inline std::int64_t cell(float x) {
  const auto i = static_cast<std::int64_t>(x);
  return static_cast<float>(i) > x ? i - 1 : i;
}

}  // namespace

float valueNoise(float x, float y, std::uint32_t seed) {
  const std::int64_t ix = cell(x), iy = cell(y);
  const auto fx = static_cast<float>(ix), fy = static_cast<float>(iy);
  const float tx = smooth(x - fx), ty = smooth(y - fy);
  const float a = latticeValue(ix, iy, seed), b = latticeValue(ix + 1, iy, seed);
  const float c = latticeValue(ix, iy + 1, seed), d = latticeValue(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) * (1.f - ty) + (c + (d - c) * tx) * ty;
}

Rgb Texture::eval(float u, float v) const {
  switch (kind) {
    case Kind::Solid:
      return colors[0];
    case Kind::Checker: {
      const std::int64_t k = cell(u / period) + cell(v / period);
      return colors[static_cast<std::size_t>(k & 1) % colors.size()];
    }
    case Kind::Stripes: {
      const std::int64_t k = cell((axis == 0 ? u : v) / period);
      const auto n = static_cast<std::int64_t>(colors.size());
      return colors[static_cast<std::size_t>(((k % n) + n) % n)];
    }
    case Kind::Noise: {
      // Two octaves: blotches plus finer grain, like a printed or painted surface.
      const float n = 0.7f * valueNoise(u / scale, v / scale, seed) +
                      0.3f * valueNoise(3.1f * u / scale, 3.1f * v / scale, seed + 17u);
      return (colors[0] + Rgb::Constant(amplitude * n)).cwiseMax(0.f).cwiseMin(255.f);
    }
    case Kind::Wood: {
      // Grain lines run along v; the noise warp makes them wander like real veneer.
      const float warp = 1.2f * valueNoise(u / scale, v / (6.f * scale), seed);
      const float s = 0.5f + 0.5f * std::sin(6.28318530718f * (u / period + warp));
      const float t = s * s * s;
      const Rgb c1 = colors.size() > 1 ? colors[1] : Rgb(colors[0] * 0.8f);
      const float fine = amplitude > 0.f ? amplitude * valueNoise(7.f * u / scale, 0.5f * v / scale, seed + 5u) : 0.f;
      return (colors[0] + (c1 - colors[0]) * t + Rgb::Constant(fine)).cwiseMax(0.f).cwiseMin(255.f);
    }
    case Kind::Patches: {
      // Jittered-grid Voronoi: polygonal, sharp-edged colour patches of about `scale` size.
      const float x = u / scale, y = v / scale;
      const std::int64_t cx = cell(x), cy = cell(y);
      float best = 1e30f;
      std::uint64_t best_h = 0;
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const std::uint64_t h = latticeHash(cx + dx, cy + dy, seed ^ 0x9a7c0000u);
          const float px = static_cast<float>(cx + dx) + unitFloat(h);
          const float py = static_cast<float>(cy + dy) + unitFloat(mix64(h));
          const float d = (px - x) * (px - x) + (py - y) * (py - y);
          if (d < best) {
            best = d;
            best_h = h;
          }
        }
      return colors[static_cast<std::size_t>(mix64(best_h ^ 0x51u) % colors.size())];
    }
  }
  return colors[0];
}

}  // namespace rasor::synth
