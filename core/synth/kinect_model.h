#pragma once
/// The Kinect v1 sensor model of the virtual Kinect: intrinsics, range, projector geometry and
/// the noise and dropout functions. Exposed so tests and benchmarks can state their expectation
/// from the same formulas the renderer uses.
#include <array>

namespace rasor::synth {

/// Parameters of the simulated sensor. Defaults describe a Kinect v1 at 640x480 as PCL's OpenNI
/// grabber delivers it (registered depth, metres, NaN for missing data). A scene description
/// may override any of them in its "sensor" object (same names).
struct SensorModel {
  // Colour (registered) camera: the cloud's pixel grid.
  int width = 640, height = 480;
  float fx = 525.f, fy = 525.f, cx = 319.5f, cy = 239.5f;  ///< px
  /// Valid depth range along z (m); outside it the Kinect reports nothing.
  float min_range = 0.5f, max_range = 4.5f;
  /// Projector offset along +x of the sensor frame (m). Pixels whose surface point the projector
  /// cannot see carry no depth: the Kinect's shadow bands beside object edges.
  float baseline = 0.075f;
  /// Focal length (px) of the IR camera in which disparity is measured. The 1/8-pixel disparity
  /// steps observed in real scans (1.4 mm at 0.7 m in mOSD) match ~580 px, not the 525 px of
  /// the registered colour grid.
  float disparity_focal = 580.f;
  /// Disparity resolution: 1/subpixel px.
  float subpixel = 8.f;
  /// Output depth unit (m): OpenNI delivers integer millimetres.
  float depth_unit = 0.001f;
  /// Multiplies the literature axial noise (1 = Nguyen et al. 2012 as published). Real Kinect
  /// scans at about 1 m (mOSD learn scans, table-plane residuals) show 2.2-2.6 mm where the
  /// published model gives 2.1 mm; 1.15 puts the virtual sensor inside that range.
  float noise_scale = 1.15f;
  /// Share of the axial noise variance that is spatially correlated (the Kinect matches
  /// 9x9 pattern windows, so neighbouring pixels err together), and its correlation length (px).
  float correlated_fraction = 0.6f;
  float correlation_px = 12.f;
  /// Lateral noise (px, at normal incidence): the sample position wobbles, so edges are ragged.
  float lateral_sigma_px = 0.8f;
  /// Incidence angles (deg) between which depth goes missing with rising probability.
  float grazing_start_deg = 78.f, grazing_full_deg = 88.f;
  /// Probability that a pixel right beside a depth edge (on the far side) is missing, and the
  /// depth jump (m) that counts as an edge.
  float edge_dropout = 0.3f;
  float edge_jump = 0.02f;
  /// Colour noise sigma (0..255 units per channel); mOSD shows ~1.5 local std on a plain table.
  float colour_noise = 1.2f;
  /// Per-scan sensor pose jitter: translation sigma per axis (m) and rotation sigma per axis (deg).
  float jitter_translation = 0.002f;
  float jitter_rotation_deg = 0.2f;
  /// Columns/rows without depth at the image border (left, top, right, bottom), px: registration
  /// of depth to colour leaves them empty (measured on PCL's Kinect stream: about 7/17/33/8).
  std::array<int, 4> border{7, 17, 33, 8};
};

/// Axial (depth) noise sigma in metres at depth z (m) and incidence angle theta (rad) between
/// the viewing ray and the surface normal, after Nguyen, Izadi & Lovell, "Modeling Kinect
/// Sensor Noise for Improved 3D Reconstruction and Tracking", 3DIMPVT 2012:
///   sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001 / sqrt(z) * theta^2 / (pi/2 - theta)^2.
/// Theta is clamped to 84 deg, where the term would explode; such pixels are mostly dropped.
/// This is the noise of the sensor's output, quantisation included.
float axialNoiseSigma(float z, float theta);

/// Lateral noise sigma in pixels (same paper): 0.8 + 0.035 theta / (pi/2 - theta), scaled so
/// that `lateral_sigma_px` is the value at normal incidence.
float lateralNoiseSigmaPx(const SensorModel& s, float theta);

/// Depth step (m) between neighbouring quantised disparities at depth z.
float disparityStep(const SensorModel& s, float z);

/// Depth as the sensor reports it: disparity f*b/z rounded to 1/subpixel px, converted back
/// and rounded to the output unit.
float quantiseDepth(const SensorModel& s, float z);

/// Sigma (m) of the Gaussian noise added before quantisation, chosen so that the quantised
/// output has the total sigma noise_scale * axialNoiseSigma(z, theta).
float preQuantisationSigma(const SensorModel& s, float z, float theta);

/// Probability that a pixel seen at incidence angle theta (rad) is missing.
float grazingDropoutProbability(const SensorModel& s, float theta);

}  // namespace rasor::synth
