#pragma once
/// First and second moments of a point subset, the start of every plane, spread and axis estimate.
#include <Eigen/Dense>

#include <vector>

#include "core/common/point_types.h"

namespace rasor {

struct Moments {
  Eigen::Vector3d mean{0, 0, 0};                ///< centroid (m)
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  ///< population covariance (m^2)
};

/// Mean and population covariance of cloud.points[i] for i in idx, accumulated in double in
/// index order (two passes, so distant clouds lose no precision); zero for an empty set.
Moments momentsOf(const Cloud& cloud, const std::vector<int>& idx);

/// Mean of cloud.points[i] for i in idx, summed in double in index order (m); zero when empty.
Eigen::Vector3d meanOf(const Cloud& cloud, const std::vector<int>& idx);

/// Sum over idx of (p - mean)(p - mean)^T in double, in index order (m^2): momentsOf's covariance
/// times |idx|. Six scalar sums, not a 3 x 3 product per point (5x faster, the same bits).
Eigen::Matrix3d scatterAbout(const Cloud& cloud, const std::vector<int>& idx, const Eigen::Vector3d& mean);

/// Extents (m) of a point subset along its three main axes, smallest first: the lengths of the
/// uniform bars with the same spreads, sqrt(12 x covariance eigenvalue). Zero for an empty set.
Eigen::Vector3f axisExtents(const Cloud& cloud, const std::vector<int>& idx);

/// Extent (m) along the main axis, axisExtents()(2). Every algorithm's "longer than any tabletop
/// object" background rule measures segments with it.
float majorLength(const Cloud& cloud, const std::vector<int>& idx);

}  // namespace rasor
