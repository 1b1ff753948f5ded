#pragma once
/// Algebraic (Kasa) least-squares circle fit in 2-D: minimises sum (x^2 + y^2 + D x + E y + F)^2,
/// one 3x3 solve, no iteration. Callers centre their points first (for example on their mean) so
/// the normal equations stay well conditioned at sensor distances.
#include <Eigen/Dense>

#include <cmath>

namespace rasor {

class KasaCircleFit {
 public:
  /// Adds one point (m, in the caller's centred 2-D frame).
  void add(double x, double y) {
    const Eigen::Vector3d row(x, y, 1);
    a_.noalias() += row * row.transpose();
    b_ += row * (-(x * x + y * y));
  }

  /// Centre (m, same frame as the points) and squared radius (m^2) of the best circle; false
  /// when the points fit no circle (collinear, too few: a non-finite or non-positive r^2).
  bool solve(Eigen::Vector2d& centre, double& radius2) const {
    const Eigen::Vector3d s = a_.ldlt().solve(b_);
    centre = Eigen::Vector2d(-s(0) / 2, -s(1) / 2);
    radius2 = centre.x() * centre.x() + centre.y() * centre.y() - s(2);
    return std::isfinite(radius2) && radius2 > 0;
  }

 private:
  Eigen::Matrix3d a_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
};

}  // namespace rasor
