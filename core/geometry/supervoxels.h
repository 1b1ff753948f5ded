#pragma once
/// RASOR's own supervoxels and convexity merging, on a voxel cloud that lies on a known grid (the
/// preprocessing voxel grid): Voxel Cloud Connectivity Segmentation (Papon et al., CVPR 2013) and
/// Locally Convex Connected Patches (Stein et al., CVPR 2014), as PCL's SupervoxelClustering and
/// LCCPSegmentation define them, with deliberate differences:
///  - supervoxels grow synchronously: in every round each voxel looks at the supervoxels that own
///    one of its neighbours and takes the nearest if it is nearer than its current owner (ties: the
///    lower supervoxel id), instead of supervoxels taking turns in a list, so no container's
///    iteration order shapes the result;
///  - voxels are the points of the cloud; two are adjacent when their grid cells touch (26
///    neighbours, found on a CellIndex aligned to the grid: no octree) and their centroids lie
///    within 1.5 voxel edges, which keeps stray voxels at depth jumps from connecting surfaces.
/// Voxel normals and each growth round run on the OpenMP team from 1000 voxels on (one barrier
/// per round: 0.4 of 1.6 ms saved on lccp's 2000-voxel remainder of a learn scan, 2 cores); a
/// round reads only the previous round's owners, so nothing depends on the thread count. Inside
/// auto's parallel candidates the team is one thread.
#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/common/point_types.h"

namespace rasor {

/// Parameters of the supervoxel clustering (the meaning of PCL's SupervoxelClustering). No
/// defaults here: `lccp` fills every field from its parameters (declared once, in lccp.cpp).
struct SupervoxelSettings {
  float voxel_edge{};              ///< m: edge of the grid the voxels lie on (one voxel per cell)
  Eigen::Vector3f grid_origin{0, 0, 0};  ///< m: a corner of that grid
  float seed_resolution{};         ///< m: edge of the seed grid, i.e. the typical supervoxel diameter
  float colour_importance{};       ///< weight of |rgb1 - rgb2| / 255 in the distance
  float spatial_importance{};      ///< weight of |x1 - x2| / seed_resolution
  float normal_importance{};       ///< weight of 1 - |n1 . n2|
  int refine_iterations{};         ///< extra rounds: voxel normals within the supervoxel, reseed, regrow
};

/// One supervoxel: means over its voxels.
struct Supervoxel {
  Eigen::Vector3f centroid{0, 0, 0};  ///< m
  Eigen::Vector3f normal{0, 0, 0};    ///< unit; the normalised sum of its voxels' normals (sensor side)
  Eigen::Vector3f rgb{0, 0, 0};       ///< 0..255
  int voxels = 0;                     ///< voxels grown into it (filled-in specks not counted)
};

/// Supervoxels of a voxel cloud with their adjacency.
struct SupervoxelGraph {
  std::vector<Supervoxel> supervoxels;
  /// Per cloud point: its supervoxel (index into `supervoxels`), or -1. Voxels the growth did not
  /// reach (specks no seed connects to) take the supervoxel of the nearest grown voxel within two
  /// voxel edges; they change no centroid, normal or adjacency.
  std::vector<std::int32_t> voxel_supervoxel;
  /// Pairs (a, b), a < b, of supervoxels with touching voxels; sorted.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::size_t unreached = 0;  ///< voxels the growth did not reach (before the fill-in)
};

/// Supervoxels of `voxels` (finite points; non-finite ones get -1). Seeds: per occupied cell of a
/// seed_resolution grid the voxel nearest to the cell's centre (cells sharing one get one seed),
/// kept when more than 1/20 of the voxels a flat disc of radius seed_resolution / 2 would hold lie
/// within that radius. Growth: int(1.8 seed_resolution / voxel_edge) - 1 rounds, centroids
/// updated after each. Voxel normals: the least-squares plane of the voxel, its neighbours and
/// their neighbours (each counted as often as it is reached, as PCL's octree walk does), oriented
/// towards the sensor at the origin.
SupervoxelGraph computeSupervoxels(const Cloud& voxels, const SupervoxelSettings& settings);

/// Parameters of the convexity merging (the meaning of PCL's LCCPSegmentation); filled by `lccp`.
struct ConvexitySettings {
  float concavity_tolerance{};   ///< deg: concave connections with flatter normals still connect
  bool sanity_check{};           ///< cut connections whose patches meet only at a singular point
  bool smoothness_check{};       ///< cut connections that form a step
  float smoothness_threshold{};  ///< allowed step, as a fraction of voxel_edge
  float voxel_edge{};            ///< m (smoothness check only)
  float seed_resolution{};       ///< m (smoothness check only)
  int k_factor{};                ///< extended convexity: common convexly connected neighbours needed; 0 off
  int min_segment_size{};        ///< segments of at most this many supervoxels join their largest neighbour
};

/// LCCP segment of every supervoxel: supervoxels are joined across convex connections (region
/// growing), then small segments are merged. Segment ids are dense, numbered in order of their
/// lowest supervoxel.
std::vector<std::uint32_t> convexSegments(const SupervoxelGraph& graph, const ConvexitySettings& settings);

}  // namespace rasor
