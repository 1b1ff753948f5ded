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
/// Colour (format 3, a deviation from the thesis, see recognizer.h and colour.h): every view also
/// stores the colour histogram of its training cluster and a colour error model built the same
/// way from the same neighbours (median and scaled MAD of their colour distances: colour_mu0,
/// colour_sigma0), with a pooled colour background (colour mu, sigma).
///
/// Model file (extension .vfh by convention), little-endian:
///   bytes 0-7    magic "RASORVFH"
///   bytes 8-11   uint32 format version (kModelFormatVersion)
///   bytes 12-15  uint32 H, length of the JSON header
///   H bytes      UTF-8 JSON: {"objects": [names], "descriptors": n, "bins": 308,
///                "descriptor": {leaf, normal_k, normal_cell, min_points, size_component},
///                "background": {mu, sigma}, "colour": {bins, mu, sigma} (version 3),
///                "training": {...}}
///   n records    int32 object index, float32 phi_deg, theta_deg, mu0, sigma0,
///                float32[3] extent (version >= 2), float32 colour_mu0, colour_sigma0 and
///                float32[kColourBins] colour histogram (version 3), float32[308] histogram
///   8 bytes      uint64 FNV-1a hash of every preceding byte
/// Loading checks magic, version, sizes and hash, then every number against its range (finite
/// histograms and error models, positive sigmas, descriptor parameters that can work), so a
/// damaged or hand-made file is one FormatError naming the file and the field, never a crash.
/// Version 1 files (no extents) and version 2 files (no colour) still load; their views have NaN
/// extents or no colour, which switches the size or colour check of recognition off for them.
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

constexpr std::uint32_t kModelFormatVersion = 3;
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
  /// Colour error model of this descriptor (chi-square units of colour.h); unused without colour.
  float colour_mu0 = 0.f, colour_sigma0 = 0.f;
};

/// Compact copy of a model's histograms for the k-NN scan (derived, never saved). Only the bins
/// that are non-zero in some model descriptor are kept (about 130 of 308 for turntable models:
/// the size component is off and a view covers a narrow viewpoint band), ordered by how much they
/// usually separate two descriptors, so the bounded scan reads little and stops early. A bin that
/// is zero in every model descriptor adds the query's own value to every chi-square distance.
struct VfhScanIndex {
  std::vector<int> bins;        ///< live bins in scan order
  std::vector<float> values;    ///< rows x stride, row-major, zero beyond bins.size()
  std::size_t rows = 0;
  int stride = 0;               ///< bins.size() rounded up to the scan's block of 16
  const float* source = nullptr;  ///< VfhModel::histograms.data() it was built from
};

struct VfhModel {
  std::vector<std::string> objects;
  std::vector<ModelView> views;
  std::vector<float> histograms;  ///< views.size() x kVfhBins, row-major
  float mu = 0.f, sigma = 0.f;    ///< background error model (pooled)
  /// True when the views carry colour (format 3); false for older files, which switches the
  /// colour check off.
  bool has_colour = false;
  std::vector<float> colours;            ///< views.size() x kColourBins, row-major (has_colour)
  float colour_mu = 0.f, colour_sigma = 0.f;  ///< pooled colour background (has_colour)
  DescriptorParams descriptor;
  nlohmann::json training = nlohmann::json::object();  ///< free-form training record (sources, options)
  /// Built by load() and trainModel(). After changing `histograms` call buildScanIndex() again;
  /// a model whose index does not match its histograms (a copy, or rows added) is scanned in
  /// full, which gives the same neighbours, only slower.
  VfhScanIndex scan_index;

  std::size_t size() const { return views.size(); }
  const float* histogram(std::size_t i) const { return histograms.data() + i * kVfhBins; }
  const float* colour(std::size_t i) const { return colours.data() + i * kColourBins; }
  /// Number of descriptors of object o (n_d_omega of eq. 3.5).
  int countOf(int object) const;
  /// (Re)builds scan_index from histograms.
  void buildScanIndex();
  /// True when scan_index describes the current histograms.
  bool scanIndexValid() const {
    return scan_index.rows == size() && scan_index.source == histograms.data() && histograms.size() == size() * kVfhBins;
  }

  /// Writes the model file atomically (format 3; format 2 when the model has no colour, so an
  /// old model stays what it was). IoError when it cannot be written.
  void save(const std::string& path) const;
  /// Reads a model file. IoError (missing / unreadable), FormatError naming the file and what is
  /// wrong (not a model, unsupported version, truncated, hash mismatch, bad header, a value out
  /// of range).
  static VfhModel load(const std::string& path);
};

/// One training view turned into a descriptor.
struct TrainingView {
  std::string object;
  float phi_deg = NAN, theta_deg = NAN;
  VfhHistogram hist{};
  Eigen::Vector3f extent = Eigen::Vector3f::Constant(NAN);  ///< ClusterDescriptor::extent (m)
  ColourHistogram colour{};                                  ///< ClusterDescriptor::colour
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
    v.colour = d.colour;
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
  /// Lower bound of colour_sigma_0 (colour chi-square units). Neighbouring turntable views of a
  /// plain object differ in colour by almost nothing, but a segment in a scene carries a few
  /// points of its surroundings and other light: the colour check must tolerate that much.
  float min_colour_sigma = 0.03f;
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

/// The training views a model holds (histograms, colour, extents, angles, object names), so it
/// can be retrained with more views (`train --base`): training is a function of these alone.
/// ParameterError when the model has no colour (format 1 / 2: its views are incomplete).
std::vector<TrainingView> trainingViewsOf(const VfhModel& model, const std::string& source = "model");

/// Descriptor of a labelled segment of a recorded scan: the points cloud[indices] are the
/// object. FormatError naming the scan when the segment is too small for a descriptor.
TrainingView makeSegmentView(const Scan& scan, const std::vector<int>& indices, const std::string& object, const DescriptorParams& params);

/// Reads a point-index file (whitespace-separated integers in [0, points), as PCL's
/// `*_indices_*.txt`). FormatError naming the file for anything else, or for no index at all.
std::vector<int> loadIndexFile(const std::string& path, std::size_t points);

/// Builds the model and its error model from descriptors. An object with a single view (one
/// labelled recording) borrows the median error model of the other objects' views. Throws
/// ParameterError when `views` is empty or no object has two views (no error model possible).
VfhModel trainModel(const std::vector<TrainingView>& views, const TrainOptions& options, ProgressSink* progress = nullptr);

}  // namespace rasor
