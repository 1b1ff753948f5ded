#pragma once
/// The VFH object model: one descriptor per training view with its object, view angles and the
/// error model of thesis section 3.2.2, plus the pooled background error model; training from
/// labelled views and the versioned model file.
///
/// Error model. Each descriptor stands for a small range of object orientations. The chi-square
/// distances from the descriptor to the other training views of the same object that fall inside
/// that range (|d phi| <= phi range, |d theta| <= theta range; by default one turntable step in
/// each angle, so up to 8 neighbours) are the errors a correct match to this descriptor makes:
/// their median and scaled median absolute deviation (robust stand-ins for the thesis' mean and
/// standard deviation, since a few neighbours with one outlier are common on boxes) are mu_0
/// and sigma_0. The pooled mean mu and standard
/// deviation sigma of all these errors over all descriptors are the background model. Views
/// without known angles (recorded scans) use their `fallback_neighbours` nearest same-object
/// descriptors instead.
///
/// Model file (extension .vfh by convention), little-endian:
///   bytes 0-7    magic "RASORVFH"
///   bytes 8-11   uint32 format version (kModelFormatVersion)
///   bytes 12-15  uint32 H, length of the JSON header
///   H bytes      UTF-8 JSON: {"objects": [names], "descriptors": n, "bins": 308,
///                "descriptor": {leaf, normal_k, normal_cell, min_points, size_component},
///                "background": {mu, sigma}, "training": {...}}
///   n records    int32 object index, float32 phi_deg, theta_deg, mu0, sigma0,
///                float32[3] extent (version 2 only), float32[308] histogram
///   8 bytes      uint64 FNV-1a hash of every preceding byte
/// Loading checks magic, version, sizes and hash, so truncated or altered files are reported.
/// Version 1 files (no extents) still load; their views have NaN extents, which switches the
/// size check of recognition off for them.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/progress.h"
#include "core/io/scan.h"
#include "core/recognition/vfh.h"

namespace rasor {

constexpr std::uint32_t kModelFormatVersion = 2;
/// Oldest model format this build still reads.
constexpr std::uint32_t kModelFormatOldestVersion = 1;

/// Per-descriptor data besides the histogram.
struct ModelView {
  int object = 0;                ///< index into VfhModel::objects
  float phi_deg = 0.f;           ///< object rotation of the view (deg); NaN when unknown
  float theta_deg = 0.f;         ///< sensor elevation of the view (deg); NaN when unknown
  float mu0 = 0.f, sigma0 = 0.f; ///< error model of this descriptor (chi-square units)
  /// Principal-axis extents of the view's object cluster, largest first (m); NaN when unknown.
  Eigen::Vector3f extent = Eigen::Vector3f::Constant(NAN);
};

struct VfhModel {
  std::vector<std::string> objects;
  std::vector<ModelView> views;
  std::vector<float> histograms;  ///< views.size() x kVfhBins, row-major
  float mu = 0.f, sigma = 0.f;    ///< background error model (pooled)
  DescriptorParams descriptor;
  nlohmann::json training = nlohmann::json::object();  ///< free-form training record (sources, options)

  std::size_t size() const { return views.size(); }
  const float* histogram(std::size_t i) const { return histograms.data() + i * kVfhBins; }
  /// Number of descriptors of object o (n_d_omega of eq. 3.5).
  int countOf(int object) const;

  /// Writes the model file atomically. IoError when it cannot be written.
  void save(const std::string& path) const;
  /// Reads a model file. IoError (missing / unreadable), FormatError naming the file and what is
  /// wrong (not a model, unsupported version, truncated, hash mismatch, bad header).
  static VfhModel load(const std::string& path);
};

/// One training view turned into a descriptor.
struct TrainingView {
  std::string object;
  float phi_deg = NAN, theta_deg = NAN;
  VfhHistogram hist{};
  Eigen::Vector3f extent = Eigen::Vector3f::Constant(NAN);  ///< ClusterDescriptor::extent (m)
  std::string source;

  /// The view of `object` at the given angles with a computed descriptor (histogram and extent).
  static TrainingView of(const std::string& object, float phi_deg, float theta_deg, const ClusterDescriptor& d,
                         const std::string& source = "") {
    TrainingView v;
    v.object = object;
    v.phi_deg = phi_deg;
    v.theta_deg = theta_deg;
    v.hist = d.hist;
    v.extent = d.extent;
    v.source = source;
    return v;
  }
};

/// Training options (descriptor parameters are stored in the model).
struct TrainOptions {
  DescriptorParams descriptor;
  float phi_range_deg = 0.f;    ///< error-model range in phi; 0 = the object's smallest phi step
  float theta_range_deg = 0.f;  ///< error-model range in theta; 0 = the object's smallest theta step
  int fallback_neighbours = 4;  ///< neighbours for views without angles
  /// Lower bound of sigma_0 as a fraction of mu_0: a handful of neighbours can agree by chance,
  /// and a near-zero sigma_0 would make the quotient reject every slightly different match.
  float min_relative_sigma = 0.15f;
};

/// Indices of the object cluster of a labelled training view: the ground-truth object with the
/// most points when the scan has ground truth (support and background excluded), otherwise the
/// largest object candidate of the `euclidean` segmenter with its defaults (support plane removed).
/// Empty when nothing is found. `gt_object` receives the ground-truth object id (0 without GT).
std::vector<int> trainingCluster(const Scan& scan, std::uint32_t* gt_object = nullptr);

/// Descriptor of one labelled view. Throws FormatError naming the source when no object cluster
/// or no descriptor can be made.
TrainingView makeTrainingView(const Scan& scan, const std::string& object, float phi_deg, float theta_deg,
                              const DescriptorParams& params);

/// Reads a folder of training views. A folder written by `rasor-cli synth-turntable` (views.json)
/// gives object name and angles; otherwise every .pcd / .ply in it is one view without angles,
/// named `object` if given, else by the ground-truth object name, else by the folder name.
/// Object names from views.json are the model file's stem (resources/objects/NAME.json -> NAME).
std::vector<TrainingView> loadTrainingFolder(const std::string& folder, const DescriptorParams& params,
                                             const std::string& object = "", ProgressSink* progress = nullptr);

/// Builds the model and its error model from descriptors. Throws ParameterError when `views` is
/// empty or an object has a single view (no error model possible).
VfhModel trainModel(const std::vector<TrainingView>& views, const TrainOptions& options, ProgressSink* progress = nullptr);

}  // namespace rasor
