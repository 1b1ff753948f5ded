#pragma once
/// Dense uniform grid over a subset of a cloud with one linked list per cell. Building is O(n)
/// with no hashing, and a neighbourhood query reads (2 reach + 1)^3 array slots, which is what
/// makes k-nearest normals and Euclidean clustering on voxelized scans take a millisecond or two.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/common/point_types.h"

namespace rasor {

class CellIndex {
 public:
  /// @param cloud   points to index (kept by reference; must outlive the index)
  /// @param indices subset to index; all finite points when empty
  /// @param cell    requested cell edge (m); grown when the bounding box would need more than
  ///                `max_cells` rows of cells or 65535 cells along x, so memory stays bounded
  ///                on sparse, wide clouds
  CellIndex(const Cloud& cloud, const std::vector<int>& indices, float cell, std::size_t max_cells = std::size_t(1) << 22);
  /// As above, with the cell boundaries on the lattice through `origin` (m) instead of at the
  /// points' lower bound: for a voxel cloud, the lattice of the voxel grid that made it puts each
  /// voxel in a cell of its own when `cell` is that grid's edge (and the cell is not grown).
  CellIndex(const Cloud& cloud, const std::vector<int>& indices, float cell, const Eigen::Vector3f& origin,
            std::size_t max_cells = std::size_t(1) << 22);

  /// Cell layers along z (the slowest axis of cellOrder()).
  int layers() const { return dims_[2]; }
  /// First position of layer z in cellOrder() (z = layers(): the end).
  std::uint32_t layerStart(int z) const { return row_start_[static_cast<std::size_t>(z) * dims_[1]]; }

  /// Lower corner of cell (0, 0, 0) (m).
  const Eigen::Vector3f& origin() const { return origin_; }

  /// Actual cell edge (m), >= the requested one.
  float cell() const { return cell_; }
  bool empty() const { return sorted_.empty(); }
  /// The indexed points ordered cell by cell (x fastest, then y, then z): visiting points in
  /// this order keeps consecutive neighbourhood queries in cache.
  const std::vector<int>& cellOrder() const { return sorted_; }

  /// Calls f(j) for every indexed point j in the cells within `reach` cells of p (a cube).
  /// Points of one row of cells are contiguous, so a query reads (2 reach + 1)^2 short ranges.
  template <typename F>
  void forCellsAround(const Eigen::Vector3f& p, int reach, F&& f) const {
    if (sorted_.empty()) return;
    const int cx = coord(p.x(), 0), cy = coord(p.y(), 1), cz = coord(p.z(), 2);
    const int x0 = std::max(0, cx - reach), x1 = std::min(dims_[0] - 1, cx + reach);
    const int y0 = std::max(0, cy - reach), y1 = std::min(dims_[1] - 1, cy + reach);
    const int z0 = std::max(0, cz - reach), z1 = std::min(dims_[2] - 1, cz + reach);
    if (x0 > x1) return;
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y) {
        const std::size_t row = static_cast<std::size_t>(z) * dims_[1] + y;
        const std::uint16_t* b = xs_.data() + row_start_[row];
        const std::uint16_t* e = xs_.data() + row_start_[row + 1];
        if (b == e) continue;
        // Rows are short (a few dozen points), so two binary searches find the x range.
        const std::uint16_t* lo = std::lower_bound(b, e, static_cast<std::uint16_t>(x0));
        const std::uint16_t* hi = std::upper_bound(lo, e, static_cast<std::uint16_t>(x1));
        for (const int* it = sorted_.data() + (lo - xs_.data()), *end = sorted_.data() + (hi - xs_.data()); it != end; ++it)
          f(*it);
      }
  }

  /// Visits every indexed point in cell order and calls f(i, visit), where visit(g) calls g(j)
  /// for every indexed point j in the cells within `reach` of i's cell (i itself included).
  /// Sweeping in order lets each neighbouring row's x range advance monotonically: no search
  /// per query, which is what makes per-point neighbourhoods (normals) cheap.
  template <typename F>
  void sweep(int reach, F&& f) const {
    sweepPositions(reach, [&](std::uint32_t pos, auto&& ranges) {
      f(sorted_[pos], [&](auto&& g) {
        ranges([&](std::uint32_t lo, std::uint32_t hi) {
          for (std::uint32_t q = lo; q < hi; ++q) g(sorted_[q]);
        });
      });
    });
  }

  /// The same sweep in positions of cellOrder(): f(pos, ranges), where ranges(g) calls g(lo, hi)
  /// for each neighbouring row's contiguous run [lo, hi) of positions, so per-point data laid
  /// out in cell order is read as a few contiguous runs.
  /// `z_begin`, `z_end`: only the cell layers [z_begin, z_end) (all by default); the sweep of a
  /// layer range visits the positions of those layers, in order, which follow each other in
  /// cellOrder(), so ranges split between threads cover every position once.
  template <typename F>
  void sweepPositions(int reach, F&& f, int z_begin = 0, int z_end = -1) const {
    const int span = 2 * reach + 1;
    std::vector<std::uint32_t> lo(span * span), hi(span * span), end(span * span);
    if (z_end < 0 || z_end > dims_[2]) z_end = dims_[2];
    for (int z = std::max(0, z_begin); z < z_end; ++z)
      for (int y = 0; y < dims_[1]; ++y) {
        const std::size_t row = static_cast<std::size_t>(z) * dims_[1] + y;
        const std::uint32_t b = row_start_[row], e = row_start_[row + 1];
        if (b == e) continue;
        int rows = 0;
        for (int dz = -reach; dz <= reach; ++dz)
          for (int dy = -reach; dy <= reach; ++dy) {
            const int zz = z + dz, yy = y + dy;
            if (zz < 0 || yy < 0 || zz >= dims_[2] || yy >= dims_[1]) continue;
            const std::size_t r = static_cast<std::size_t>(zz) * dims_[1] + yy;
            lo[rows] = hi[rows] = row_start_[r];
            end[rows] = row_start_[r + 1];
            if (lo[rows] != end[rows]) ++rows;
          }
        for (std::uint32_t pos = b; pos < e; ++pos) {
          const int x = xs_[pos];
          for (int k = 0; k < rows; ++k) {
            while (lo[k] < end[k] && xs_[lo[k]] + reach < x) ++lo[k];
            if (hi[k] < lo[k]) hi[k] = lo[k];
            while (hi[k] < end[k] && xs_[hi[k]] <= x + reach) ++hi[k];
          }
          auto ranges = [&](auto&& g) {
            for (int k = 0; k < rows; ++k)
              if (lo[k] < hi[k]) g(lo[k], hi[k]);
          };
          f(pos, ranges);
        }
      }
  }

  template <typename F>
  void forRadius(const Eigen::Vector3f& p, float radius, F&& f) const {
    const int reach = static_cast<int>(std::ceil(radius / cell_));
    const float r2 = radius * radius;
    forCellsAround(p, reach, [&](int j) {
      if ((cloud_.points[j].getVector3fMap() - p).squaredNorm() <= r2) f(j);
    });
  }

 private:
  /// Cell coordinate; may lie outside [0, dims) for query points outside the bounds (callers clamp).
  int coord(float v, int axis) const { return static_cast<int>(std::floor((v - origin_[axis]) * inv_)); }
  void build(const std::vector<int>& indices, float cell, const Eigen::Vector3f* origin, std::size_t max_cells);
  const Cloud& cloud_;
  float cell_ = 0, inv_ = 0;
  Eigen::Vector3f origin_{0, 0, 0};
  int dims_[3] = {0, 0, 0};
  // Compact layout (a dense per-cell table would span megabytes and miss the cache): points
  // sorted by row (y, z) and, within a row, by x cell; a dense table over rows only.
  std::vector<std::uint32_t> row_start_;  ///< per (z, y) row, plus one: first position in sorted_
  std::vector<std::uint16_t> xs_;         ///< x cell of each sorted point
  std::vector<int> sorted_;               ///< indexed points, cell by cell
};

/// Euclidean clusters of `indices` (cloud indices) with connection distance `tolerance` (m),
/// using a CellIndex. Clusters outside [min_size, max_size] are dropped. Each cluster is sorted
/// and clusters are ordered by their smallest index, so the result is deterministic.
std::vector<std::vector<int>> cellClusters(const Cloud& cloud, const std::vector<int>& indices, float tolerance,
                                           int min_size, int max_size);

/// As cellClusters, but two points within `tolerance` are only connected when link(i, j) is
/// true (e.g. a height condition).
template <typename Link>
std::vector<std::vector<int>> cellClustersWhere(const Cloud& cloud, std::vector<int> indices, float tolerance,
                                                int min_size, int max_size, Link&& link) {
  std::sort(indices.begin(), indices.end());
  std::vector<std::vector<int>> clusters;
  if (indices.empty()) return clusters;
  const CellIndex grid(cloud, indices, tolerance);
  // 0 = not a member, 1 = unvisited member, 2 = visited
  std::vector<std::uint8_t> state(cloud.size(), 0);
  for (int i : indices) state[i] = 1;
  std::vector<int> queue;
  queue.reserve(indices.size());
  const float r2 = tolerance * tolerance;
  const int reach = static_cast<int>(std::ceil(tolerance / grid.cell()));
  for (int seed : indices) {
    if (state[seed] != 1) continue;
    queue.clear();
    queue.push_back(seed);
    state[seed] = 2;
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const int i = queue[h];
      const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
      grid.forCellsAround(p, reach, [&](int j) {
        if (state[j] == 1 && (cloud.points[j].getVector3fMap() - p).squaredNorm() <= r2 && link(i, j)) {
          state[j] = 2;
          queue.push_back(j);
        }
      });
    }
    const int n = static_cast<int>(queue.size());
    if (n >= min_size && n <= max_size) {
      std::sort(queue.begin(), queue.end());
      clusters.push_back(queue);
    }
  }
  return clusters;
}

}  // namespace rasor
