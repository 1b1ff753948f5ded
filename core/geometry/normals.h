#pragma once
/// Surface normals from the k nearest neighbours, searched on a dense cell grid.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/point_types.h"

namespace rasor {

/// Unit normal per cloud point from the k nearest points (the point itself included, as PCL's
/// k-search does): the smallest-eigenvalue direction of their covariance. Neighbours are looked
/// for in the 3 x 3 x 3 cells of edge `cell` (m) around each point, so for a voxelized cloud
/// with cell = voxel edge this is exact k-NN out to one cell and cheap; a point with fewer than
/// three points in reach gets a NaN normal. Sign is arbitrary (oriented towards the sensor at
/// the origin). Non-finite points get NaN normals.
///
/// With `only`, normals are computed for those point indices alone (the others stay NaN), each
/// still from its neighbours among all points: the same values as for the whole cloud, at the
/// cost of the points asked for.
std::vector<Eigen::Vector3f> estimateNormalsKnn(const Cloud& cloud, int k, float cell,
                                                const std::vector<int>* only = nullptr);

}  // namespace rasor

namespace rasor {

/// Per point: 1 when the normal of its k nearest points (the point itself included; the
/// orthogonal least-squares plane, as estimateNormalsKnn) is within `max_angle` (rad) of `up`
/// in either direction, else 0. Cheaper than estimateNormalsKnn: the normal comes from a few
/// steps of inverse iteration on the 3 x 3 covariance started at `up`, no eigen solver.
std::vector<std::uint8_t> facingUp(const Cloud& cloud, const Eigen::Vector3f& up, int k, float cell, float max_angle);

}  // namespace rasor
