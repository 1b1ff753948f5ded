#include "core/geometry/moments.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace rasor {

Eigen::Vector3d meanOf(const Cloud& cloud, const std::vector<int>& idx) {
  double x = 0, y = 0, z = 0;
  for (int i : idx) {
    const auto& p = cloud.points[i];
    x += p.x, y += p.y, z += p.z;
  }
  return Eigen::Vector3d(x, y, z) / double(std::max<std::size_t>(1, idx.size()));
}

Eigen::Matrix3d scatterAbout(const Cloud& cloud, const std::vector<int>& idx, const Eigen::Vector3d& mean) {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  const double mx = mean.x(), my = mean.y(), mz = mean.z();
  for (int i : idx) {
    const auto& p = cloud.points[i];
    const double dx = double(p.x) - mx, dy = double(p.y) - my, dz = double(p.z) - mz;
    xx += dx * dx, xy += dx * dy, xz += dx * dz, yy += dy * dy, yz += dy * dz, zz += dz * dz;
  }
  Eigen::Matrix3d s;
  s << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return s;
}

Moments momentsOf(const Cloud& cloud, const std::vector<int>& idx) {
  Moments m;
  m.mean = meanOf(cloud, idx);
  m.cov = scatterAbout(cloud, idx, m.mean) / double(std::max<std::size_t>(1, idx.size()));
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
