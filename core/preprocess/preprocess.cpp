#include "core/preprocess/preprocess.h"

#include <cmath>
#include <limits>
#include <unordered_map>

namespace rasor {

const ParameterBinding<PreprocessParams>& preprocessBinding() {
  using P = PreprocessParams;
  static const auto binding = [] {
    ParameterBinding<P> b;
    b.group("preprocess")
        .flag(&P::crop, "crop", "Crop to field of view", true,
              "Keep only points inside the axis-aligned field-of-view box (sensor frame).")
        .number([](P& p) -> float& { return p.box_min.x(); }, "crop_x_min", "Crop x min", "m", -5, 5, 0.05, -0.5,
                "Left edge of the field-of-view box (sensor x, right is positive).")
        .number([](P& p) -> float& { return p.box_max.x(); }, "crop_x_max", "Crop x max", "m", -5, 5, 0.05, 0.5,
                "Right edge of the field-of-view box.")
        .number([](P& p) -> float& { return p.box_min.y(); }, "crop_y_min", "Crop y min", "m", -5, 5, 0.05, -0.5,
                "Top edge of the box (sensor y points down).")
        .number([](P& p) -> float& { return p.box_max.y(); }, "crop_y_max", "Crop y max", "m", -5, 5, 0.05, 0.5,
                "Bottom edge of the box.")
        .number([](P& p) -> float& { return p.box_min.z(); }, "crop_z_min", "Crop z min", "m", 0, 10, 0.05, 0.4,
                "Nearest depth kept; the Kinect is unreliable below 0.4 m.")
        .number([](P& p) -> float& { return p.box_max.z(); }, "crop_z_max", "Crop z max", "m", 0, 10, 0.05, 1.5,
                "Farthest depth kept.")
        .number(&P::leaf, "leaf_size", "Voxel size", "m", 0, 0.1, 0.001, 0.01,
                "Edge of the voxel grid that averages position and colour; 0 disables it.");
    return b;
  }();
  return binding;
}

std::vector<ParameterSpec> preprocessSpecs() { return preprocessBinding().specs(); }

PreprocessParams preprocessParams(const ParameterSet& s) { return preprocessBinding().read(s); }

std::vector<std::uint32_t> Preprocessed::backProject(const std::vector<std::uint32_t>& voxel_labels) const {
  std::vector<std::uint32_t> out(point_to_voxel.size(), 0);
  for (std::size_t i = 0; i < point_to_voxel.size(); ++i) {
    const int v = point_to_voxel[i];
    if (v >= 0 && static_cast<std::size_t>(v) < voxel_labels.size()) out[i] = voxel_labels[v];
  }
  return out;
}

std::vector<std::vector<int>> Preprocessed::expand(const std::vector<std::vector<int>>& voxel_sets) const {
  std::vector<int> owner(cloud->size(), -1);
  for (std::size_t s = 0; s < voxel_sets.size(); ++s)
    for (int v : voxel_sets[s]) owner[v] = static_cast<int>(s);
  std::vector<std::vector<int>> out(voxel_sets.size());
  for (std::size_t s = 0; s < voxel_sets.size(); ++s) {
    std::size_t n = 0;
    for (int v : voxel_sets[s]) n += voxel_size[v];
    out[s].reserve(n);
  }
  for (std::size_t i = 0; i < point_to_voxel.size(); ++i) {
    const int v = point_to_voxel[i];
    if (v >= 0 && owner[v] >= 0) out[owner[v]].push_back(static_cast<int>(i));
  }
  return out;
}

namespace {
thread_local PreprocessCache* t_cache = nullptr;
}  // namespace

ScopedPreprocessCache::ScopedPreprocessCache(PreprocessCache* cache) : previous_(t_cache) { t_cache = cache; }
ScopedPreprocessCache::~ScopedPreprocessCache() { t_cache = previous_; }

PreprocessCache* currentPreprocessCache() { return t_cache; }

bool samePreprocessing(const PreprocessParams& a, const PreprocessParams& b) {
  return a.crop == b.crop && a.box_min == b.box_min && a.box_max == b.box_max && a.leaf == b.leaf;
}

Preprocessed preprocess(const Cloud& input, const PreprocessParams& params) {
  if (t_cache)
    if (auto hit = t_cache->lookup(input, params)) return *hit;
  return preprocessUncached(input, params);
}

Preprocessed preprocessUncached(const Cloud& input, const PreprocessParams& params) {
  Preprocessed out;
  const std::size_t n = input.size();
  out.point_to_voxel.assign(n, -1);

  // Pass 1: which points survive, and their bounds (needed for the voxel index). Without
  // branches: a Kinect frame's invalid pixels come in ragged patches, so a branch per point
  // mispredicts often (0.8 instead of 1.0 ms per 640x480 frame). Every index is written and the
  // count advances only for the kept ones. NaN fails every comparison, so the finite crop box
  // drops non-finite points too; without cropping the box is infinite and the test is explicit.
  std::vector<int> keep(n);
  std::size_t kept = 0;
  const float inf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f box_lo = params.crop ? params.box_min : Eigen::Vector3f::Constant(-inf);
  const Eigen::Vector3f box_hi = params.crop ? params.box_max : Eigen::Vector3f::Constant(inf);
  float lx = inf, ly = inf, lz = inf, hx = -inf, hy = -inf, hz = -inf;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = input.points[i].x, y = input.points[i].y, z = input.points[i].z;
    const bool in = (x >= box_lo.x()) & (x <= box_hi.x()) & (y >= box_lo.y()) & (y <= box_hi.y()) &
                    (z >= box_lo.z()) & (z <= box_hi.z()) & (std::abs(x) < inf) & (std::abs(y) < inf) &
                    (std::abs(z) < inf);
    keep[kept] = static_cast<int>(i);
    kept += in;
    lx = std::min(lx, in ? x : inf), ly = std::min(ly, in ? y : inf), lz = std::min(lz, in ? z : inf);
    hx = std::max(hx, in ? x : -inf), hy = std::max(hy, in ? y : -inf), hz = std::max(hz, in ? z : -inf);
  }
  keep.resize(kept);
  if (keep.empty()) return out;
  const Eigen::Vector3f lo(lx, ly, lz), hi(hx, hy, hz);
  out.grid_origin = lo;

  struct Acc {
    double x = 0, y = 0, z = 0, r = 0, g = 0, b = 0;
    int n = 0;
  };
  std::vector<Acc> acc;
  auto add = [&](int voxel, const PointT& p) {
    Acc& a = acc[voxel];
    a.x += p.x; a.y += p.y; a.z += p.z; a.r += p.r; a.g += p.g; a.b += p.b; ++a.n;
  };

  if (params.leaf <= 0.f) {
    acc.resize(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
      out.point_to_voxel[keep[k]] = static_cast<int>(k);
      add(static_cast<int>(k), input.points[keep[k]]);
    }
  } else {
    const float inv = 1.f / params.leaf;
    const Eigen::Vector3i dims = ((hi - lo) * inv).array().floor().cast<int>() + 1;
    const std::uint64_t cells = static_cast<std::uint64_t>(dims.x()) * dims.y() * dims.z();
    auto cell = [&](const PointT& p) {
      const int ix = std::min(dims.x() - 1, static_cast<int>((p.x - lo.x()) * inv));
      const int iy = std::min(dims.y() - 1, static_cast<int>((p.y - lo.y()) * inv));
      const int iz = std::min(dims.z() - 1, static_cast<int>((p.z - lo.z()) * inv));
      return (static_cast<std::uint64_t>(iz) * dims.y() + iy) * dims.x() + ix;
    };
    acc.reserve(keep.size() / 4 + 16);
    if (cells <= (1ull << 25)) {  // dense grid: 128 MB at most, O(n) with no hashing
      std::vector<int> grid(cells, -1);
      for (int i : keep) {
        const auto& p = input.points[i];
        int& v = grid[cell(p)];
        if (v < 0) { v = static_cast<int>(acc.size()); acc.emplace_back(); }
        out.point_to_voxel[i] = v;
        add(v, p);
      }
    } else {
      std::unordered_map<std::uint64_t, int> grid;
      grid.reserve(keep.size() / 4);
      for (int i : keep) {
        const auto& p = input.points[i];
        auto [it, inserted] = grid.try_emplace(cell(p), static_cast<int>(acc.size()));
        if (inserted) acc.emplace_back();
        out.point_to_voxel[i] = it->second;
        add(it->second, p);
      }
    }
  }

  out.cloud->resize(acc.size());
  out.cloud->width = static_cast<std::uint32_t>(acc.size());
  out.cloud->height = 1;
  out.cloud->is_dense = true;
  out.voxel_size.resize(acc.size());
  for (std::size_t v = 0; v < acc.size(); ++v) {
    const Acc& a = acc[v];
    const double inv = 1.0 / a.n;
    PointT& p = out.cloud->points[v];
    p.x = static_cast<float>(a.x * inv);
    p.y = static_cast<float>(a.y * inv);
    p.z = static_cast<float>(a.z * inv);
    p.r = static_cast<std::uint8_t>(std::lround(a.r * inv));
    p.g = static_cast<std::uint8_t>(std::lround(a.g * inv));
    p.b = static_cast<std::uint8_t>(std::lround(a.b * inv));
    p.a = 255;
    out.voxel_size[v] = a.n;
  }
  return out;
}

}  // namespace rasor
