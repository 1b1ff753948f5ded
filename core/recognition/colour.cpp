#include "core/recognition/colour.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace rasor {

namespace {

/// 0 below lo, 1 above hi, linear between.
float ramp(float x, float lo, float hi) { return std::clamp((x - lo) / (hi - lo), 0.f, 1.f); }

/// Weight of a point's colour that votes by hue, given saturation s and value v in [0, 1]: the
/// sensor's colour noise (about 1-2 units) leaves no hue in dark or nearly grey points.
float saturationRamp(float s) { return ramp(s, 0.10f, 0.20f); }
float darkRamp(float v) { return ramp(v, 0.10f, 0.20f); }

/// The grey vote: the first of the two nearest intensity bins (relative to the grey block) and
/// the share of the second.
struct GreySplit {
  int bin;
  float t;
};
GreySplit greySplit(float v) {
  if (v <= 0.5f) return {0, ramp(v, 0.15f, 0.5f)};
  return {1, ramp(v, 0.5f, 0.85f)};
}

/// Adds the chromatic vote: hue shared between the two nearest 30-deg sectors, saturation
/// between the two rings. mx > mn here (a grey point has no chroma).
void addHue(ColourHistogram& h, float r, float g, float b, float mx, float mn, float s, float chroma) {
  float hue;  // [0, 6)
  if (mx == r) {
    hue = (g - b) / (mx - mn) + 6.f;  // in [5, 7]
    if (hue >= 6.f) hue -= 6.f;       // exact (Sterbenz), what fmod(hue, 6) gives
  } else if (mx == g) {
    hue = (b - r) / (mx - mn) + 2.f;
  } else {
    hue = (r - g) / (mx - mn) + 4.f;
  }
  const float x = hue * (kHueBins / 6.f) - 0.5f;  // bin centres at 15, 45, ... deg
  const float fl = std::floor(x);
  const float f = x - fl;
  int i0 = static_cast<int>(fl);  // in [-1, kHueBins - 1]
  if (i0 < 0) i0 += kHueBins;
  const int i1 = i0 + 1 == kHueBins ? 0 : i0 + 1;
  const float t = ramp(s, 0.3f, 0.7f);  // ring 0 centred at 0.3, ring 1 at 0.7
  h[i0] += chroma * (1.f - f) * (1.f - t);
  h[i1] += chroma * f * (1.f - t);
  h[kHueBins + i0] += chroma * (1.f - f) * t;
  h[kHueBins + i1] += chroma * f * t;
}

void addGrey(ColourHistogram& h, float grey, GreySplit split) {
  const int g0 = kHueBins * kSaturationRings + split.bin;
  h[g0] += grey * (1.f - split.t);
  h[g0 + 1] += grey * split.t;
}

/// Everything of a point's vote that depends on one 8-bit channel value alone, computed once by
/// the same expressions as addColour, so the 8-bit path below gives identical sums.
struct ChannelTables {
  float value[256];       ///< c / 255
  float dark[256];        ///< darkRamp(c / 255)
  GreySplit grey[256];    ///< greySplit(c / 255)
};

const ChannelTables& channelTables() {
  static const ChannelTables t = [] {
    ChannelTables x{};
    for (int c = 0; c < 256; ++c) {
      x.value[c] = static_cast<float>(c) / 255.f;
      x.dark[c] = darkRamp(x.value[c]);
      x.grey[c] = greySplit(x.value[c]);
    }
    return x;
  }();
  return t;
}

/// addColour(h, r, g, b, 1) for 8-bit channels, without the divisions that only depend on one
/// channel value (about a third of the time per point).
void addColour8(ColourHistogram& h, const ChannelTables& tab, std::uint8_t r8, std::uint8_t g8, std::uint8_t b8) {
  const std::uint8_t mx8 = std::max({r8, g8, b8}), mn8 = std::min({r8, g8, b8});
  const float v = tab.value[mx8], c = tab.value[mx8 - mn8];
  const float s = v > 0.f ? c / v : 0.f;
  const float chroma = saturationRamp(s) * tab.dark[mx8];
  const float grey = 1.f - chroma;
  if (chroma > 0.f) addHue(h, r8, g8, b8, mx8, mn8, s, chroma);
  if (grey > 0.f) addGrey(h, grey, tab.grey[mx8]);
}

}  // namespace

void addColour(ColourHistogram& h, float r, float g, float b, float w) {
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const float v = mx / 255.f, c = (mx - mn) / 255.f;
  const float s = v > 0.f ? c / v : 0.f;
  const float chroma = w * saturationRamp(s) * darkRamp(v);
  const float grey = w - chroma;
  if (chroma > 0.f) addHue(h, r, g, b, mx, mn, s, chroma);
  if (grey > 0.f) addGrey(h, grey, greySplit(v));
}

ColourHistogram colourHistogram(const Cloud& cloud, const std::vector<int>& indices) {
  ColourHistogram h{};
  const ChannelTables& tab = channelTables();
  double n = 0;
  for (int i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= cloud.size()) continue;
    const PointT& p = cloud.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    addColour8(h, tab, p.r, p.g, p.b);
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
