#pragma once
/// Open containers seen from above, shared by every algorithm: a bowl's or a cup's inside and the
/// band of its outer wall below the near rim meet only at the rim, a sharp edge with normals
/// turned nearly opposite, and the inside next to the near rim is hidden behind it, so algorithms
/// cut the two apart as they cut two objects. What ties them is the rim: the inside's highest
/// voxels (the far half of the rim) and the band's (the near half) lie on one circle.
///
/// A smaller Object candidate B joins a larger one A when, on the first support plane that
/// facesSensorUp:
///  - both reach the same height (highest voxels within kRimHeight) and A is an inside (its
///    highest voxel at least kRimDepth above its median height),
///  - their rims (voxels within kRimBand of their top, at least kRimMinVoxels each) fit one
///    circle of radius at most kRimMaxRadius with RMS below kRimRms, as thin arcs (at most
///    kRimStray of the rim voxels inside kRimMiddle of the radius or kRimOff off the circle) on
///    opposite sides (mean directions from the centre at least 90 deg apart),
///  - and at most kRimStray of all their voxels project beyond the circle by more than kRimOff.
/// Two objects of one height side by side have straight or flat tops and bodies beyond any circle
/// through them; a saucer or a box under a cup stays lower.
#include <Eigen/Core>
#include <vector>

#include "core/common/point_types.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

constexpr float kRimHeight = 0.02f;      ///< tops within this (m)
constexpr float kRimDepth = 0.015f;      ///< an inside's top above its median height (m)
constexpr float kRimBand = 0.01f;        ///< a rim: voxels within this of the top (m)
constexpr std::size_t kRimMinVoxels = 5;  ///< voxels in each rim (a bowl's near or far half rim: 13-54 on mOSD)
constexpr double kRimRms = 0.01;         ///< both rims within this RMS of one circle (m)
constexpr double kRimMaxRadius = 0.2;    ///< m
constexpr double kRimMiddle = 0.6;       ///< the circle's middle: within this share of its radius
constexpr double kRimOff = 0.015;        ///< a rim voxel this far from the circle (m) is off it
constexpr double kRimStray = 0.05;       ///< at most this share of the rim voxels in the middle, and off the circle

/// Joins each outer band into the inside it belongs to (see above); `supports` are the support
/// planes (unit normals towards the sensor). Returns how many candidates were joined into others
/// and, when any was, notes it (the same words in every algorithm's diagnostics).
int joinContainerRims(const Cloud& cloud, const std::vector<Eigen::Vector4f>& supports, VoxelSegments& segments,
                      Diagnostics& diagnostics);

}  // namespace rasor
