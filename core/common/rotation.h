#pragma once
/// The one instantiation of Eigen's Quaternion::FromTwoVectors for floats. It copes with
/// opposite vectors through a JacobiSVD of a 2x3 matrix, about 9 s of compile time in every unit
/// that instantiates it; the plane frame (geometry) and the scene parser (synth) share this one.
#include <Eigen/Core>

namespace rasor {

/// Rotation matrix of the shortest rotation taking direction `from` onto direction `to` (neither
/// needs to be unit length; opposite directions give a half turn about a deterministic axis).
Eigen::Matrix3f rotationBetween(const Eigen::Vector3f& from, const Eigen::Vector3f& to);

}  // namespace rasor
