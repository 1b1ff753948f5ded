#pragma once
/// PCL reference pipelines for `rasor-cli bench`. They are built from PCL 1.13's own classes only
/// (no RASOR geometry), run in the same process on the same clouds as the RASOR algorithms, and
/// return labels for every input point so their quality can be scored the same way. They are
/// measuring sticks, not product segmenters, and are therefore not in the SegmenterRegistry.
///
///  - `pcl-euclidean`: the plain PCL tabletop pipeline. removeNaNFromPointCloud, CropBox,
///    VoxelGrid, SACSegmentation (one RANSAC plane), ProjectInliers + ConvexHull of the plane,
///    ExtractPolygonalPrismData above the hull, EuclideanClusterExtraction of the prism content.
///  - `pcl-rgrgb`: removeNaNFromPointCloud, CropBox, VoxelGrid, dominant-plane support removal
///    (the SACSegmentation plane's inliers are support), RegionGrowingRGB on the other voxels.
///  - `pcl-rgrgb-full`: the same without the voxel grid, i.e. RegionGrowingRGB on every cropped
///    point, as PCL's region-growing tutorial runs it (seconds per scan); sizes scale with
///    `full_size_factor`.
///  - `pcl-lccp`: removeNaNFromPointCloud, CropBox, dominant-plane support removal on every cropped
///    point, then SupervoxelClustering + LCCPSegmentation with the values of PCL's LCCP example
///    (the quality anchor among PCL pipelines).
#include <string>
#include <vector>

#include "core/io/scan.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/segmentation.h"

namespace rasor {

/// Parameters of both baselines; the defaults mirror RASOR's defaults (shared crop box and 1 cm
/// voxels from preprocessSpecs(), `euclidean`'s plane and cluster values, `cbs`' colour thresholds).
struct BaselineParams {
  PreprocessParams pre;                 ///< crop box and voxel edge (m)
  float plane_distance = 0.015f;        ///< RANSAC inlier distance (m)
  int plane_iterations = 1000;          ///< RANSAC hypotheses (PCL seeds its sampler with a constant)
  float prism_min_height = 0.0f;        ///< prism slab above the table hull (m), measured towards the sensor
  float prism_max_height = 0.5f;
  float cluster_tolerance = 0.02f;      ///< EuclideanClusterExtraction tolerance (m)
  int min_cluster_size = 50;            ///< voxels
  int max_cluster_size = 1000000;       ///< voxels
  float rg_distance = 0.02f;            ///< RegionGrowingRGB neighbour distance (m)
  float rg_point_colour = 25.f;         ///< RegionGrowingRGB point colour threshold (RGB distance, 0-255 scale)
  float rg_region_colour = 6.f;         ///< RegionGrowingRGB region colour threshold
  int rg_min_cluster_size = 200;        ///< voxels (cbs' minimum segment size); PCL merges smaller regions into neighbours
  int rg_neighbours = 100;              ///< RegionGrowingRGB's k-nearest neighbours per point (PCL default)
  /// pcl-rgrgb-full: input points per 1 cm voxel at mOSD range, to turn voxel counts into point counts.
  int full_size_factor = 10;
  // pcl-lccp: the defaults of PCL 1.13's example_lccp_segmentation.cpp.
  float sv_voxel_resolution = 0.0075f;   ///< supervoxel octree voxel (m)
  float sv_seed_resolution = 0.03f;      ///< supervoxel seed spacing (m)
  float sv_colour_importance = 0.f;
  float sv_spatial_importance = 1.f;
  float sv_normal_importance = 4.f;
  float lccp_concavity_tolerance = 10.f;  ///< deg
  float lccp_smoothness_threshold = 0.1f;
};

/// Names of the baselines, in report order: {"pcl-euclidean", "pcl-rgrgb", "pcl-rgrgb-full", "pcl-lccp"}.
const std::vector<std::string>& baselineNames();
/// True when `name` is one of baselineNames().
bool isBaseline(const std::string& name);
/// One-line description for listings.
std::string baselineDescription(const std::string& name);

/// Runs a baseline on a scan. Timings per stage, labels for every input point (0 = none),
/// segments with support marked. Throws AlgorithmError for an unknown name. Empty or all-NaN
/// input gives zero segments.
Segmentation runBaseline(const std::string& name, const Scan& scan, const BaselineParams& params = {});

}  // namespace rasor
