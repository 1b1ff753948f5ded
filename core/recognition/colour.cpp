#include "core/recognition/colour.h"

#include <algorithm>
#include <cmath>

namespace rasor {

namespace {

/// 0 below lo, 1 above hi, linear between.
float ramp(float x, float lo, float hi) { return std::clamp((x - lo) / (hi - lo), 0.f, 1.f); }

}  // namespace

void addColour(ColourHistogram& h, float r, float g, float b, float w) {
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float v = mx / 255.f, c = (mx - mn) / 255.f;
  const float s = v > 0.f ? c / v : 0.f;
  // The sensor's colour noise (about 1-2 units) leaves no hue in dark or nearly grey points.
  const float chroma = w * ramp(s, 0.10f, 0.20f) * ramp(v, 0.10f, 0.20f);
  const float grey = w - chroma;
  if (chroma > 0.f) {
    float hue;  // [0, 6)
    if (mx == r)
      hue = std::fmod((g - b) / (mx - mn) + 6.f, 6.f);
    else if (mx == g)
      hue = (b - r) / (mx - mn) + 2.f;
    else
      hue = (r - g) / (mx - mn) + 4.f;
    const float x = hue * (kHueBins / 6.f) - 0.5f;  // bin centres at 15, 45, ... deg
    const float fl = std::floor(x);
    const float f = x - fl;
    const int i0 = (static_cast<int>(fl) % kHueBins + kHueBins) % kHueBins, i1 = (i0 + 1) % kHueBins;
    const float t = ramp(s, 0.3f, 0.7f);  // ring 0 centred at 0.3, ring 1 at 0.7
    h[i0] += chroma * (1.f - f) * (1.f - t);
    h[i1] += chroma * f * (1.f - t);
    h[kHueBins + i0] += chroma * (1.f - f) * t;
    h[kHueBins + i1] += chroma * f * t;
  }
  if (grey > 0.f) {
    const int g0 = kHueBins * kSaturationRings;
    if (v <= 0.5f) {
      const float t = ramp(v, 0.15f, 0.5f);
      h[g0] += grey * (1.f - t);
      h[g0 + 1] += grey * t;
    } else {
      const float t = ramp(v, 0.5f, 0.85f);
      h[g0 + 1] += grey * (1.f - t);
      h[g0 + 2] += grey * t;
    }
  }
}

ColourHistogram colourHistogram(const Cloud& cloud, const std::vector<int>& indices) {
  ColourHistogram h{};
  double n = 0;
  for (int i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= cloud.size()) continue;
    const PointT& p = cloud.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    addColour(h, p.r, p.g, p.b);
    n += 1;
  }
  if (n > 0)
    for (float& v : h) v = static_cast<float>(v / n);
  return h;
}

float colourDistance(const float* a, const float* b) {
  float s = 0.f;
  for (int i = 0; i < kColourBins; ++i) {
    const float t = a[i] + b[i];
    if (t > 0.f) {
      const float d = a[i] - b[i];
      s += d * d / t;
    }
  }
  return s;
}

float colourDistance(const ColourHistogram& a, const ColourHistogram& b) { return colourDistance(a.data(), b.data()); }

}  // namespace rasor
