#pragma once
/// Colour evidence for recognition (a deviation from the thesis, see recognizer.h): a small
/// hue / saturation histogram of an object cluster with separate bins for unsaturated points.
///
/// Why this histogram. VFH sees geometry only, so on a real shelf any box of a model box's size
/// matched it. Colour tells those boxes apart, but must not depend on the light: the sensor
/// (real Kinect or the virtual one) multiplies the surface colour by a shading factor
/// (ambient + diffuse * cos), which changes intensity but neither hue nor saturation. So chromatic
/// points vote by hue (12 sectors of 30 deg, linearly shared between the two nearest sectors so a
/// small hue shift moves weight smoothly instead of jumping a bin) and saturation (two rings,
/// also shared linearly). Points whose hue is meaningless (saturation below about 0.15, or too
/// dark for the sensor's colour noise to leave a hue) vote instead for three intensity bins
/// (dark, grey, light): white, grey and black boxes differ only there. A point between the two
/// regimes splits its vote smoothly. The histogram sums to 1 and is compared by chi-square
/// distance (0 = identical, 2 = disjoint).
#include <array>
#include <vector>

#include "core/io/scan.h"

namespace rasor {

constexpr int kHueBins = 12;        ///< hue sectors of 30 deg
constexpr int kSaturationRings = 2; ///< saturation rings (centres 0.3 and 0.7)
constexpr int kGreyBins = 3;        ///< intensity bins of unsaturated points (centres 0.15, 0.5, 0.85)
constexpr int kColourBins = kHueBins * kSaturationRings + kGreyBins;
using ColourHistogram = std::array<float, kColourBins>;

/// Adds one point's colour (channels 0..255) with weight w to the unnormalised histogram h.
void addColour(ColourHistogram& h, float r, float g, float b, float w = 1.f);

/// Normalised colour histogram of cloud[indices] (out-of-range and non-finite points skipped).
/// All zeros when no point is usable.
ColourHistogram colourHistogram(const Cloud& cloud, const std::vector<int>& indices);

/// Chi-square distance of two normalised colour histograms, in [0, 2].
float colourDistance(const ColourHistogram& a, const ColourHistogram& b);
float colourDistance(const float* a, const float* b);

}  // namespace rasor
