#pragma once
/// Plane fitting: seeded RANSAC plus least-squares refinement.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/point_types.h"

namespace rasor {

struct PlaneFit {
  Eigen::Vector4f coefficients{0, 0, 0, 0};  ///< unit normal (a, b, c) and d; ax + by + cz + d = 0
  std::vector<int> inliers;                  ///< indices into the cloud passed in
  bool valid() const { return !inliers.empty(); }
};

struct RansacOptions {
  float distance = 0.01f;   ///< inlier distance (m)
  int iterations = 200;     ///< hypotheses tried
  std::uint32_t seed = 1;   ///< random seed; same seed, same plane
  /// When non-zero, only planes whose normal is within `max_angle` (rad) of this axis count.
  Eigen::Vector3f axis{0, 0, 0};
  float max_angle = 0.2f;
  bool refine = true;  ///< least-squares refit on the inliers, then re-collect inliers
};

/// RANSAC plane over `indices` (all points when empty). Returns an invalid fit when fewer than
/// three usable points exist. The normal is oriented towards `axis` when given, else towards the
/// origin (the sensor).
PlaneFit ransacPlane(const Cloud& cloud, const std::vector<int>& indices, const RansacOptions& options);

/// Least-squares plane through the given points (smallest-eigenvalue direction of the covariance).
Eigen::Vector4f fitPlaneLeastSquares(const Cloud& cloud, const std::vector<int>& indices);

}  // namespace rasor
