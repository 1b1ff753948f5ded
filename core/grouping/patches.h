#pragma once
/// Over-segmentation of a scan into small smooth surface patches on the voxel grid, the support
/// surfaces, and the pairwise relations (features) between patches that touch or that only a
/// nearer occluder or a depth shadow separates in the image. Shared by training, segmentation
/// and the ground-truth-free agreement score, so all three see exactly the same patches.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/grouping/classifier.h"
#include "core/io/scan.h"
#include "core/params/binding.h"
#include "core/params/schema.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmentation.h"

namespace rasor::grouping {

/// Version of the feature definitions below; a model file trained on another version is refused.
constexpr std::uint32_t kFeatureVersion = 2;  // 2: occluded pairs limited by metric width, not pixels

/// Names of the pair features, in column order (documented in patches.cpp and README).
const std::vector<std::string>& featureNames();

/// Over-segmentation and relation parameters. The bound fields are declared once, with their
/// specs and defaults, in patchBinding() (no initializers here, so no second default); the
/// others are fixed tuning constants or derived from the voxel size.
struct PatchParams {
  PreprocessParams pre;
  float adjacency = 0.016f;       ///< derived from the voxel size: voxels closer than this (m) are neighbours
  float normal_angle;             ///< neighbouring voxel normals within this (deg) join a patch
  float seed_angle;               ///< every voxel normal within this (deg) of the patch seed's
  float colour;                   ///< RGB distance (0-255) of a voxel to its patch's mean colour
  int max_patch;                  ///< patch size cap (voxels)
  int min_patch;                  ///< smaller patches join the neighbour they touch most
  float support_margin;           ///< support plane inlier distance (m)
  int support_min_size;           ///< voxels a connected support surface needs
  float support_angle = 25.f;     ///< voxel normal within this (deg) of the support normal
  int max_supports = 3;
  float occluder_width;           ///< widest occluder or shadow (m, at the nearer patch's depth) that relates two patches
  float occluder_depth;           ///< a gap pixel occludes when nearer than both ends by this (m)
  float max_gap_distance = 0.3f;  ///< 3-D distance across an occluded gap (m)
  std::uint32_t seed;             ///< RANSAC seed
};

/// The over-segmentation parameters as typed parameters (group "algorithm"), without the
/// preprocessing.
const ParameterBinding<PatchParams>& patchBinding();
/// The specs of patchBinding().
std::vector<ParameterSpec> patchSpecs();
/// Reads them (and the preprocessing) from a set whose schema includes both.
PatchParams patchParams(const ParameterSet& set);

/// Per patch: shape, colour and position summaries the features use.
struct Patch {
  int size = 0;                       ///< voxels
  Eigen::Vector3f centroid{0, 0, 0};  ///< m
  Eigen::Vector3f normal{0, 0, 1};    ///< least-squares plane normal, towards the sensor
  Eigen::Vector3f mean_normal{0, 0, 1};  ///< mean voxel normal (not normalised)
  float plane_rms = 0;                ///< RMS distance to its plane (m)
  float curvature = 0;                ///< 1 - |mean of voxel normals|: 0 flat, grows with bending
  bool cylinder = false;              ///< a cylinder fit exists
  Eigen::Vector3f axis{0, 0, 1}, axis_point{0, 0, 0};
  float radius = 0, cylinder_rms = 0;  ///< m
  Eigen::Vector3f colour{0, 0, 0};    ///< mean RGB 0-255
  float intensity = 0;                ///< mean (r+g+b)/3
  std::vector<float> rg_hist, int_hist;  ///< normalised rg chromaticity (6x6) and intensity (8) histograms
  float height = 0, bottom = 0;       ///< centroid and lowest voxel above the dominant support (m)
  float up_cos = 0;                   ///< |normal . up|
  float depth = 0;                    ///< mean z (m)
};

/// Relation between two patches a < b.
struct PatchPair {
  int a = 0, b = 0;
  int contact = 0;         ///< voxel neighbour pairs across the boundary (0 when not touching)
  int occluded_lines = 0;  ///< image rows/columns crossing an occluded gap from a to b
  /// Of those, the lines across which a surface can run on hidden behind the occluder (one end at
  /// most 3 times the hidden width plus occluder_depth behind the other). Unless they are at
  /// least half the lines, the gap adds nothing to the pair's grouping weight.
  int continuing_lines = 0;
  double gap_px = 0, gap_3d = 0, gap_dz = 0;  ///< sums over those lines
  double cos_sum = 0, convex = 0, dz_sum = 0, colour_sum = 0;  ///< sums over contacts
};

/// Everything derived from one scan.
struct PatchGraph {
  Preprocessed pre;
  std::vector<Eigen::Vector3f> normals;  ///< per voxel
  std::vector<int> voxel_patch;          ///< per voxel: patch, -1 support, -2 unused
  std::vector<std::vector<int>> patch_voxels;
  std::vector<Patch> patches;
  std::vector<std::vector<int>> support_voxels;
  std::vector<Eigen::Vector4f> support_planes;  ///< normal towards the sensor
  Eigen::Vector3f up{0, -1, 0};
  float support_d = 0;  ///< height of a point p above the dominant support: up . p + support_d
  bool has_support = false;
  std::vector<PatchPair> pairs;
  FeatureMatrix features;  ///< one row per pair, raw (unstandardised)
  std::vector<double> weights;  ///< per pair: sqrt(contact + occluded lines, those only where they mostly continue), the grouping weight
};

/// Builds patches, supports and pair features; stage timings go into `timings` when given.
PatchGraph buildPatchGraph(const Scan& scan, const PatchParams& params, Segmentation* timings = nullptr);

/// Majority ground-truth object (0 = none) of every patch and the fraction of its points with it.
void patchGroundTruth(const Scan& scan, const PatchGraph& g, std::vector<std::uint32_t>& object,
                      std::vector<float>& purity);

}  // namespace rasor::grouping
