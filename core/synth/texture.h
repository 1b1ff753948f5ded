#pragma once
/// Surface colour functions of the virtual Kinect's primitives. Textures are evaluated in
/// surface coordinates (u, v) in metres, so a print keeps its physical size on any primitive.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace rasor::synth {

/// Linear RGB albedo, 0..255 per channel.
using Rgb = Eigen::Vector3f;

struct Texture {
  enum class Kind {
    Solid,    ///< colors[0]
    Checker,  ///< squares of side `period` alternating colors[0] / colors[1]
    Stripes,  ///< bands of width `period` along `axis`, cycling through colors
    Noise,    ///< colors[0] modulated by smooth value noise of feature size `scale`, +-`amplitude`
    Wood,     ///< grain lines (colors[0] -> colors[1]) every `period` along u, warped by noise
    Patches,  ///< sharp-edged print: Voronoi cells of size `scale`, each a palette colour (seeded)
  };
  Kind kind = Kind::Solid;
  std::vector<Rgb> colors{Rgb(128, 128, 128)};
  float period = 0.02f;     ///< m
  float scale = 0.02f;      ///< m
  float amplitude = 12.f;   ///< colour units
  int axis = 0;             ///< 0 = u, 1 = v
  std::uint32_t seed = 0;

  /// Albedo at surface coordinates (u, v) in metres.
  Rgb eval(float u, float v) const;
};

/// How a surface looks to the RGB camera and the depth sensor.
struct Material {
  Texture texture;
  /// Probability that a valid depth pixel on this surface is missing anyway (dark, shiny or
  /// transparent surfaces return too little of the projected pattern).
  float dropout = 0.f;
  /// Strength of a Blinn-Phong highlight (0 = matte, 1 = strong metal-like highlight).
  float specular = 0.f;
};

/// Smooth value noise in [-1, 1] with unit feature size (used by textures and tests).
float valueNoise(float x, float y, std::uint32_t seed);

}  // namespace rasor::synth
