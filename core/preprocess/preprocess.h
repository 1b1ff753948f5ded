#pragma once
/// Shared preprocessing of every algorithm: field-of-view crop box and a colour-averaging voxel
/// grid, with the mapping that carries voxel labels back to every input pixel.
#include <cstdint>
#include <vector>

#include "core/io/scan.h"
#include "core/params/schema.h"

namespace rasor {

/// Crop box and voxel size. Box in the sensor frame (metres).
struct PreprocessParams {
  bool crop = true;
  Eigen::Vector3f box_min{-0.5f, -0.5f, 0.4f};
  Eigen::Vector3f box_max{0.5f, 0.5f, 1.5f};
  float leaf = 0.01f;  ///< voxel edge (m); 0 disables the voxel grid
};

/// The preprocessing parameters every algorithm's schema starts with (declared once here).
std::vector<ParameterSpec> preprocessSpecs();
/// Reads the preprocessing parameters from a set whose schema includes preprocessSpecs().
PreprocessParams preprocessParams(const ParameterSet& set);

/// Result of preprocessing: an unorganized cloud of voxel centroids and the input->voxel map.
struct Preprocessed {
  Cloud::Ptr cloud{new Cloud};
  /// Per input point: index into `cloud`, or -1 when invalid or cropped.
  std::vector<int> point_to_voxel;
  /// Per voxel: number of input points averaged into it.
  std::vector<int> voxel_size;

  /// Labels per voxel -> labels per input point (0 where dropped).
  std::vector<std::uint32_t> backProject(const std::vector<std::uint32_t>& voxel_labels) const;
  /// Voxel indices -> all input indices they cover.
  std::vector<std::vector<int>> expand(const std::vector<std::vector<int>>& voxel_sets) const;
};

/// Crops and voxelizes. Centroids average position and colour (r, g, b separately). Voxels are
/// numbered in order of first appearance in the input (row-major for organized clouds), so the
/// output is deterministic. O(n) with a dense grid when the box is small enough.
Preprocessed preprocess(const Cloud& input, const PreprocessParams& params);

/// True for points with finite x, y and z.
inline bool isFinite(const PointT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace rasor
