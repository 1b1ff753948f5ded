#include "core/synth/kinect_model.h"

#include <algorithm>
#include <cmath>

#include "core/common/math.h"

namespace rasor::synth {
namespace {
constexpr float kHalfPi = kPiF / 2.f;
constexpr float kMaxTheta = 84.f * kPiF / 180.f;
}  // namespace

float axialNoiseSigma(float z, float theta) {
  const float t = std::clamp(theta, 0.f, kMaxTheta);
  const float g = t / (kHalfPi - t);
  return 0.0012f + 0.0019f * (z - 0.4f) * (z - 0.4f) + 0.0001f / std::sqrt(std::max(z, 0.1f)) * g * g;
}

float lateralNoiseSigmaPx(const SensorModel& s, float theta) {
  const float t = std::clamp(theta, 0.f, kMaxTheta);
  return s.lateral_sigma_px * (1.f + (0.035f / 0.8f) * t / (kHalfPi - t));
}

float disparityStep(const SensorModel& s, float z) {
  return z * z / (s.disparity_focal * s.baseline * s.subpixel);
}

float quantiseDepth(const SensorModel& s, float z) {
  const float fb = s.disparity_focal * s.baseline;
  // Values are positive: truncating x + 0.5 rounds like std::round without the libm call.
  const auto round_pos = [](float x) { return static_cast<float>(static_cast<long long>(x + 0.5f)); };
  const float d = round_pos(fb / std::max(z, 1e-6f) * s.subpixel) / s.subpixel;
  const float zq = fb / std::max(d, 1.f / s.subpixel);
  return s.depth_unit > 0.f ? round_pos(zq / s.depth_unit) * s.depth_unit : zq;
}

float preQuantisationSigma(const SensorModel& s, float z, float theta) {
  const float total = s.noise_scale * axialNoiseSigma(z, theta);
  const float step = disparityStep(s, z);
  // Quantisation adds ~step^2/12 of variance (uniform rounding error); never drop below half
  // the total so the noise still dithers the steps.
  const float quant = step * step / 12.f + s.depth_unit * s.depth_unit / 12.f;
  return std::sqrt(std::max(total * total - quant, 0.25f * total * total));
}

float grazingDropoutProbability(const SensorModel& s, float theta) {
  const float deg = theta * 180.f / kPiF;
  if (deg <= s.grazing_start_deg) return 0.f;
  if (deg >= s.grazing_full_deg) return 1.f;
  const float x = (deg - s.grazing_start_deg) / (s.grazing_full_deg - s.grazing_start_deg);
  return x * x * (3.f - 2.f * x);
}

}  // namespace rasor::synth
