#include "core/common/rotation.h"

#include <Eigen/Geometry>

namespace rasor {

Eigen::Matrix3f rotationBetween(const Eigen::Vector3f& from, const Eigen::Vector3f& to) {
  return Eigen::Quaternionf::FromTwoVectors(from, to).toRotationMatrix();
}

}  // namespace rasor
