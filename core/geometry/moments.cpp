#include "core/geometry/moments.h"

#include <algorithm>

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

}  // namespace rasor
