#pragma once
/// Shared preprocessing of every algorithm: field-of-view crop box and a colour-averaging voxel
/// grid, with the mapping that carries voxel labels back to every input pixel.
#include <cstdint>
#include <memory>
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
/// Consults the calling thread's PreprocessCache first (see ScopedPreprocessCache).
Preprocessed preprocess(const Cloud& input, const PreprocessParams& params);
/// The same computation, never cached.
Preprocessed preprocessUncached(const Cloud& input, const PreprocessParams& params);

/// Shares preprocessing between runs that segment the same scan with the same crop/voxel
/// parameters (parameter sweeps). Algorithms keep calling preprocess(); a sweep installs a cache
/// on its worker threads, so no segmenter needs a second entry point. A cached result's cloud is
/// shared between copies: segmenters treat it as read-only.
class PreprocessCache {
 public:
  virtual ~PreprocessCache() = default;
  /// The result for `input` (identified by address) and `params`, or nullptr to compute normally.
  /// Called from several threads at once.
  virtual std::shared_ptr<const Preprocessed> lookup(const Cloud& input, const PreprocessParams& params) = 0;
};

/// Installs a cache for the calling thread while in scope (restores the previous one on exit).
class ScopedPreprocessCache {
 public:
  explicit ScopedPreprocessCache(PreprocessCache* cache);
  ~ScopedPreprocessCache();
  ScopedPreprocessCache(const ScopedPreprocessCache&) = delete;
  ScopedPreprocessCache& operator=(const ScopedPreprocessCache&) = delete;

 private:
  PreprocessCache* previous_;
};

/// True when both select the same points and voxels (exact comparison; cache keys).
bool samePreprocessing(const PreprocessParams& a, const PreprocessParams& b);

/// True for points with finite x, y and z.
inline bool isFinite(const PointT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace rasor
