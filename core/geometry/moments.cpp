#include "core/geometry/moments.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace rasor {

Moments momentsOf(const Cloud& cloud, const std::vector<int>& idx) {
  Moments m;
  for (int i : idx) m.mean += cloud.points[i].getVector3fMap().cast<double>();
  m.mean /= double(std::max<std::size_t>(1, idx.size()));
  for (int i : idx) {
    const Eigen::Vector3d d = cloud.points[i].getVector3fMap().cast<double>() - m.mean;
    m.cov.noalias() += d * d.transpose();
  }
  m.cov /= double(std::max<std::size_t>(1, idx.size()));
  return m;
}

Eigen::Vector3f axisExtents(const Cloud& cloud, const std::vector<int>& idx) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(momentsOf(cloud, idx).cov);
  // A uniform bar of length L has standard deviation L / sqrt(12).
  Eigen::Vector3f out;
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(k))));
  return out;
}

float majorLength(const Cloud& cloud, const std::vector<int>& idx) { return axisExtents(cloud, idx)[2]; }

}  // namespace rasor
