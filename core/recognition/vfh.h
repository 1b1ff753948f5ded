#pragma once
/// Viewpoint Feature Histograms (Rusu et al. 2010) of object clusters, computed the same way at
/// training and at recognition time (thesis 3.2.1 and 3.3): the cluster is voxelized with a
/// 1 cm grid (centroid per voxel, which also smooths sensor noise), normals come from the k
/// nearest voxels, and PCL's VFHEstimation builds the 308-bin histogram with the viewpoint at
/// the sensor origin (clouds stay in the sensor frame) and the size component off by default, so
/// the descriptor does not depend on the object's distance or size.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/io/scan.h"
#include "core/recognition/colour.h"

namespace rasor {

/// Number of VFH bins (PCL's VFHSignature308: 3 x 45 angle bins, 45 distance bins, 128 viewpoint bins).
constexpr int kVfhBins = 308;
using VfhHistogram = std::array<float, kVfhBins>;

/// How a cluster becomes a descriptor. Stored in the model so recognition repeats training.
struct DescriptorParams {
  float leaf = 0.01f;         ///< voxel edge (m), thesis: one point per cubic centimetre
  int normal_k = 10;          ///< neighbours per normal (the voxel itself included)
  float normal_cell = 0.02f;  ///< neighbour search cell (m); neighbours are searched within one cell around
  int min_points = 20;        ///< clusters with fewer voxels (with a valid normal) get no descriptor
  /// Fill VFH's size component (45 bins: distance of each voxel to the centroid, in cm, not
  /// normalised). Off by default as specified, which makes the descriptor scale invariant: an
  /// object then matches a scaled look-alike (a mug a coffee pot, a keyboard a flat box).
  bool size_component = false;
};

/// A cluster's descriptor and where the cluster is.
struct ClusterDescriptor {
  bool valid = false;  ///< false when the cluster has fewer than min_points usable voxels
  VfhHistogram hist{};
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< mean of the voxel centroids (m, sensor frame)
  int voxels = 0;                                      ///< voxels that entered the histogram
  /// Extents of the voxels along their principal axes, largest first (m). VFH without its size
  /// component cannot tell a mug from a coffee pot; comparing this with the matched training
  /// view's extent can (both are the same partial view of the object).
  Eigen::Vector3f extent = Eigen::Vector3f::Zero();
  /// Colour histogram of the cluster's input points (colour.h); all zeros when invalid.
  ColourHistogram colour{};
};

/// Principal-axis extents (max - min along each eigenvector of the covariance), largest first (m).
/// Zero for fewer than two points.
Eigen::Vector3f principalExtent(const std::vector<Eigen::Vector3f>& points);

/// Voxelizes cloud[indices] (non-finite points skipped), estimates normals and computes the VFH.
/// Never throws on small or degenerate input (returns valid = false).
ClusterDescriptor describeCluster(const Cloud& cloud, const std::vector<int>& indices, const DescriptorParams& params);

/// Chi-square distance sum_i (a_i - b_i)^2 / (a_i + b_i) over bins with a_i + b_i > 0, as in
/// Rusu's VFH recognition (FLANN's ChiSquareDistance).
float chiSquare(const float* a, const float* b, int n = kVfhBins);

/// Same as chiSquare but stops early and returns a value > `bound` as soon as the partial sum
/// exceeds it (the sum only grows), which makes an exact k-NN scan cheap.
float chiSquareBounded(const float* a, const float* b, float bound, int n = kVfhBins);

}  // namespace rasor
