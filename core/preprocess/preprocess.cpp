#include "core/preprocess/preprocess.h"

#include <omp.h>

#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/common/two_threads.h"

namespace rasor {

namespace {
/// Halves of at least this many points run on two threads; below it a thread costs more than it saves.
constexpr std::size_t kParallelPoints = 50000;

}  // namespace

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

namespace {

/// Sums of one voxel, in double, in point order.
struct Acc {
  double x = 0, y = 0, z = 0, r = 0, g = 0, b = 0;
  int n = 0;
  void add(const PointT& p) {
    x += p.x, y += p.y, z += p.z, r += p.r, g += p.g, b += p.b;
    ++n;
  }
};

/// One half of the points (in point order): pass 1's survivors and bounds, pass 2's voxels.
struct Half {
  std::vector<int> keep;            ///< surviving point indices, ascending
  Eigen::Vector3f lo, hi;           ///< their bounds (m)
  std::vector<int> local;           ///< B only, per survivor: voxel in B's first-appearance numbering
  std::vector<Acc> acc;             ///< per such voxel
  std::vector<std::uint32_t> cell;  ///< B only, per such voxel: its grid cell
  std::vector<int> grid;            ///< A only: cell -> voxel of A (-1: none)
};

/// Pass 1 over points [b, e): which survive, and their bounds. Without branches: a Kinect frame's
/// invalid pixels come in ragged patches, so a branch per point mispredicts often. Every index is
/// written and the count advances only for the kept ones. NaN fails every comparison, so a finite
/// crop box drops non-finite points too; without cropping the box is infinite and the test explicit.
void survivors(const Cloud& input, const PreprocessParams& params, std::size_t b, std::size_t e, Half& h) {
  const float inf = std::numeric_limits<float>::infinity();
  const Eigen::Vector3f box_lo = params.crop ? params.box_min : Eigen::Vector3f::Constant(-inf);
  const Eigen::Vector3f box_hi = params.crop ? params.box_max : Eigen::Vector3f::Constant(inf);
  h.keep.resize(e - b);
  std::size_t kept = 0;
  float lx = inf, ly = inf, lz = inf, hx = -inf, hy = -inf, hz = -inf;
  for (std::size_t i = b; i < e; ++i) {
    const float x = input.points[i].x, y = input.points[i].y, z = input.points[i].z;
    const bool in = (x >= box_lo.x()) & (x <= box_hi.x()) & (y >= box_lo.y()) & (y <= box_hi.y()) &
                    (z >= box_lo.z()) & (z <= box_hi.z()) & (std::abs(x) < inf) & (std::abs(y) < inf) &
                    (std::abs(z) < inf);
    h.keep[kept] = static_cast<int>(i);
    kept += in;
    lx = std::min(lx, in ? x : inf), ly = std::min(ly, in ? y : inf), lz = std::min(lz, in ? z : inf);
    hx = std::max(hx, in ? x : -inf), hy = std::max(hy, in ? y : -inf), hz = std::max(hz, in ? z : -inf);
  }
  h.keep.resize(kept);
  h.lo = Eigen::Vector3f(lx, ly, lz);
  h.hi = Eigen::Vector3f(hx, hy, hz);
}

/// Dense grids (one per half) up to this many cells (64 MB each); wider, sparse clouds hash.
constexpr std::uint64_t kDenseCells = std::uint64_t(1) << 24;

}  // namespace

Preprocessed preprocessUncached(const Cloud& input, const PreprocessParams& params) {
  Preprocessed out;
  const std::size_t n = input.size();
  out.point_to_voxel.assign(n, -1);

  // Two halves of the point order, one thread each (a 640x480 frame: 2.6 -> 1.8 ms on 2 cores).
  // The merge below makes the result bit for bit that of one pass over all points: the same
  // voxel numbering (first appearance) and every voxel's sums added in point order.
  Half half[2];
  // On one thread B stays empty and A is the one pass over all points (no merge to pay for).
  const bool parallel = n >= 2 * kParallelPoints && omp_get_max_threads() > 1;
  const std::size_t cut = parallel ? n / 2 : n;
  inTwoParts(parallel, [&](int h) { survivors(input, params, h ? cut : 0, h ? n : cut, half[h]); });
  Half& A = half[0];
  Half& B = half[1];
  if (A.keep.empty() && B.keep.empty()) return out;
  const Eigen::Vector3f lo = A.lo.cwiseMin(B.lo), hi = A.hi.cwiseMax(B.hi);
  out.grid_origin = lo;

  std::vector<Acc> acc;  // per voxel, when the halves are not merged below
  const float inv = params.leaf > 0.f ? 1.f / params.leaf : 0.f;
  const Eigen::Vector3i dims = params.leaf > 0.f ? Eigen::Vector3i(((hi - lo) * inv).array().floor().cast<int>() + 1)
                                                 : Eigen::Vector3i::Ones();
  auto cell = [&](const PointT& p) {
    const int ix = std::min(dims.x() - 1, static_cast<int>((p.x - lo.x()) * inv));
    const int iy = std::min(dims.y() - 1, static_cast<int>((p.y - lo.y()) * inv));
    const int iz = std::min(dims.z() - 1, static_cast<int>((p.z - lo.z()) * inv));
    return (static_cast<std::uint64_t>(iz) * dims.y() + iy) * dims.x() + ix;
  };
  const std::uint64_t cells = static_cast<std::uint64_t>(dims.x()) * dims.y() * dims.z();
  std::vector<const Acc*> order;  // per voxel, its sums

  if (params.leaf <= 0.f) {
    // Every survivor is a voxel of its own.
    for (const Half* h : {&A, &B})
      for (int i : h->keep) {
        out.point_to_voxel[i] = static_cast<int>(acc.size());
        acc.emplace_back().add(input.points[i]);
      }
  } else if (cells > kDenseCells) {  // wide, sparse cloud: hashed cells, one pass
    std::unordered_map<std::uint64_t, int> grid;
    grid.reserve((A.keep.size() + B.keep.size()) / 4);
    for (const Half* h : {&A, &B})
      for (int i : h->keep) {
        const auto& p = input.points[i];
        auto [it, inserted] = grid.try_emplace(cell(p), static_cast<int>(acc.size()));
        if (inserted) acc.emplace_back();
        out.point_to_voxel[i] = it->second;
        acc[it->second].add(p);
      }
  } else {
    // Pass 2 per half: its voxels, numbered by first appearance within the half.
    // A fresh grid per call and half: clearing it brings it into the cache, so the random
    // accesses that follow hit there (a grid kept between calls was 0.2 ms slower per frame).
    auto pass2 = [&](int k) {
      Half& h = k == 0 ? A : B;
      if (h.keep.empty()) return;
      // Locals, not the Half's members, in the loop: the compiler then keeps them in registers.
      std::vector<int> grid(cells, -1);
      std::vector<Acc> acc_h;
      std::vector<std::uint32_t> cells_h;
      acc_h.reserve(h.keep.size() / 4 + 16);
      if (k == 1) cells_h.reserve(h.keep.size() / 4 + 16);
      // A's numbers are the global ones (its points come first); B's are renumbered below.
      std::vector<int>& number = k == 0 ? out.point_to_voxel : h.local;
      if (k == 1) number.resize(h.keep.size());
      int* const to = number.data();
      const int* const keep = h.keep.data();
      const std::size_t kept = h.keep.size();
      for (std::size_t j = 0; j < kept; ++j) {
        const auto& p = input.points[keep[j]];
        const std::uint32_t c = static_cast<std::uint32_t>(cell(p));
        int& v = grid[c];
        if (v < 0) {
          v = static_cast<int>(acc_h.size());
          acc_h.emplace_back();
          if (k == 1) cells_h.push_back(c);
        }
        to[k == 0 ? keep[j] : static_cast<int>(j)] = v;
        acc_h[v].add(p);
      }
      // The merge looks B's cells up in A's grid: A keeps its grid, B its cells.
      if (k == 0) h.grid = std::move(grid);
      h.acc = std::move(acc_h);
      h.cell = std::move(cells_h);
    };
    inTwoParts(parallel, pass2);
    // A's numbering is the global one (its points come first). B's voxels that A also has are
    // A's: their sums continue A's with B's points, in order. B's others follow A's, in B's order.
    const int na = static_cast<int>(A.acc.size());
    std::vector<int> global(B.acc.size());
    std::vector<std::uint8_t> shared(B.acc.size(), 0);
    int next = na;
    for (std::size_t v = 0; v < B.acc.size(); ++v) {
      const int a = A.grid.empty() ? -1 : A.grid[B.cell[v]];  // no grid: A kept no point
      shared[v] = a >= 0;
      global[v] = a >= 0 ? a : next++;
    }
    for (std::size_t j = 0; j < B.keep.size(); ++j) {
      const int v = B.local[j];
      out.point_to_voxel[B.keep[j]] = global[v];
      if (shared[v]) A.acc[global[v]].add(input.points[B.keep[j]]);
    }
    order.resize(next);
    for (int v = 0; v < na; ++v) order[v] = &A.acc[v];
    for (std::size_t v = 0; v < B.acc.size(); ++v)
      if (!shared[v]) order[global[v]] = &B.acc[v];
  }
  if (order.empty()) {
    order.resize(acc.size());
    for (std::size_t v = 0; v < acc.size(); ++v) order[v] = &acc[v];
  }

  out.cloud->resize(order.size());
  out.cloud->width = static_cast<std::uint32_t>(order.size());
  out.cloud->height = 1;
  out.cloud->is_dense = true;
  out.voxel_size.resize(order.size());
  for (std::size_t v = 0; v < order.size(); ++v) {
    const Acc& a = *order[v];
    const double inv_n = 1.0 / a.n;
    PointT& p = out.cloud->points[v];
    p.x = static_cast<float>(a.x * inv_n);
    p.y = static_cast<float>(a.y * inv_n);
    p.z = static_cast<float>(a.z * inv_n);
    p.r = static_cast<std::uint8_t>(std::lround(a.r * inv_n));
    p.g = static_cast<std::uint8_t>(std::lround(a.g * inv_n));
    p.b = static_cast<std::uint8_t>(std::lround(a.b * inv_n));
    p.a = 255;
    out.voxel_size[v] = a.n;
  }
  return out;
}

}  // namespace rasor
