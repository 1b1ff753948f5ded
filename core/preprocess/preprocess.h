#pragma once
/// Shared preprocessing of every algorithm: field-of-view crop box and a colour-averaging voxel
/// grid, with the mapping that carries voxel labels back to every input pixel.
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/io/scan.h"
#include "core/params/binding.h"

namespace rasor {

/// Crop box and voxel size. Box in the sensor frame (metres). The initializers are the values of
/// a default-constructed struct for code that preprocesses without a parameter set; the schema's
/// defaults come from preprocessBinding() (tst_params checks that the two agree).
struct PreprocessParams {
  bool crop = true;
  Eigen::Vector3f box_min{-0.5f, -0.5f, 0.4f};
  Eigen::Vector3f box_max{0.5f, 0.5f, 1.5f};
  float leaf = 0.01f;  ///< voxel edge (m); 0 disables the voxel grid
};

/// The preprocessing parameters every algorithm's schema starts with (declared once here).
const ParameterBinding<PreprocessParams>& preprocessBinding();
/// The specs of preprocessBinding().
std::vector<ParameterSpec> preprocessSpecs();
/// Reads the preprocessing parameters from a set whose schema includes preprocessSpecs().
PreprocessParams preprocessParams(const ParameterSet& set);

/// Results an algorithm derives from one preprocessed cloud (a neighbour graph for a radius,
/// normals for a neighbourhood), kept with that cloud. A sweep shares one Preprocessed between
/// all parameter sets of a scan, so what depends only on the cloud and a few parameters is
/// computed once per scan instead of once per experiment; a fresh Preprocessed starts empty, so
/// single runs behave exactly as without it. Thread-safe. Keys name the algorithm, the result and
/// every input that shapes it.
class DerivedCache {
 public:
  /// The value under `key`, made by `make()` on first use (concurrent first uses may both make
  /// it; one result is kept, and both are equal, because `make` is deterministic).
  template <typename T>
  std::shared_ptr<const T> get(const std::string& key, const std::function<T()>& make) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = map_.find(key);
      if (it != map_.end()) return std::static_pointer_cast<const T>(it->second);
    }
    auto value = std::make_shared<const T>(make());
    std::lock_guard<std::mutex> lock(mutex_);
    const auto [it, inserted] = map_.emplace(key, value);
    return std::static_pointer_cast<const T>(it->second);
  }
  /// Exact text of a float for keys (two values give one key only when they are equal).
  static std::string key(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return std::to_string(b);
  }
  /// Number of stored values.
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return map_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::string, std::shared_ptr<const void>> map_;
};

/// Result of preprocessing: an unorganized cloud of voxel centroids and the input->voxel map.
struct Preprocessed {
  Cloud::Ptr cloud{new Cloud};
  /// Per input point: index into `cloud`, or -1 when invalid or cropped.
  std::vector<int> point_to_voxel;
  /// Per voxel: number of input points averaged into it.
  std::vector<int> voxel_size;
  /// Lower corner of the voxel grid (m): voxel cells are [grid_origin + k leaf, grid_origin + (k+1) leaf)
  /// in each axis, so an algorithm can recover each voxel's cell from its centroid. (0, 0, 0) when empty.
  Eigen::Vector3f grid_origin{0, 0, 0};
  /// Results derived from `cloud`, shared by every copy of this result (see DerivedCache).
  std::shared_ptr<DerivedCache> derived = std::make_shared<DerivedCache>();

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

/// The cache installed on the calling thread (nullptr when none): a cache that wraps another
/// (auto's per-scan cache inside a sweep) asks it first.
PreprocessCache* currentPreprocessCache();

/// True when both select the same points and voxels (exact comparison; cache keys).
bool samePreprocessing(const PreprocessParams& a, const PreprocessParams& b);

/// True for points with finite x, y and z.
inline bool isFinite(const PointT& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace rasor
