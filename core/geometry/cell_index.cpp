#include "core/geometry/cell_index.h"

#include <algorithm>

namespace rasor {

CellIndex::CellIndex(const Cloud& cloud, const std::vector<int>& indices, float cell, std::size_t max_cells)
    : cloud_(cloud) {
  build(indices, cell, nullptr, max_cells);
}

CellIndex::CellIndex(const Cloud& cloud, const std::vector<int>& indices, float cell, const Eigen::Vector3f& origin,
                     std::size_t max_cells)
    : cloud_(cloud) {
  build(indices, cell, &origin, max_cells);
}

void CellIndex::build(const std::vector<int>& indices_in, float cell, const Eigen::Vector3f* anchor,
                      std::size_t max_cells) {
  const Cloud& cloud = cloud_;
  std::vector<int> all;
  const std::vector<int>* idx = &indices_in;
  if (indices_in.empty()) {
    all.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.points[i];
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) all.push_back(static_cast<int>(i));
    }
    idx = &all;
  }
  const auto& ids = *idx;
  if (ids.empty()) return;
  Eigen::Vector3f lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (int i : ids) {
    const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  cell_ = std::max(cell, 1e-4f);
  // The lower bound moved down onto the anchor's lattice (a whole number of cells from it).
  auto lowCorner = [&] {
    if (!anchor) return lo;
    const Eigen::Vector3d a = anchor->cast<double>();
    const Eigen::Vector3d k = ((lo.cast<double>() - a) / cell_).array().floor().matrix();
    return Eigen::Vector3f((a + k * static_cast<double>(cell_)).cast<float>().cwiseMin(lo));
  };
  Eigen::Vector3f corner, ext;
  // Grow the cell until the row table fits the budget and x cells fit 16 bits.
  for (;;) {
    corner = lowCorner();
    ext = (hi - corner).cwiseMax(Eigen::Vector3f::Constant(1e-6f));
    const double rows = (std::floor(ext.y() / cell_) + 1) * (std::floor(ext.z() / cell_) + 1);
    if (rows <= static_cast<double>(max_cells) && std::floor(ext.x() / cell_) + 1 < 65535.0) break;
    cell_ *= 1.5f;
  }
  inv_ = 1.f / cell_;
  origin_ = corner;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor(ext[a] * inv_)) + 1;
  // Counting sort by row, then each (short) row by x cell; stable, so within a cell points keep
  // the order of `indices`.
  const std::size_t rows = static_cast<std::size_t>(dims_[1]) * dims_[2];
  std::vector<std::uint32_t> row_of(ids.size());
  std::vector<std::uint16_t> x_of(ids.size());
  row_start_.assign(rows + 1, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto& p = cloud.points[ids[k]];
    const int x = std::min(dims_[0] - 1, std::max(0, coord(p.x, 0)));
    const int y = std::min(dims_[1] - 1, std::max(0, coord(p.y, 1)));
    const int z = std::min(dims_[2] - 1, std::max(0, coord(p.z, 2)));
    row_of[k] = static_cast<std::uint32_t>(static_cast<std::size_t>(z) * dims_[1] + y);
    x_of[k] = static_cast<std::uint16_t>(x);
    ++row_start_[row_of[k] + 1];
  }
  for (std::size_t r = 0; r < rows; ++r) row_start_[r + 1] += row_start_[r];
  sorted_.resize(ids.size());
  xs_.resize(ids.size());
  std::vector<std::uint32_t> fill(row_start_.begin(), row_start_.end() - 1);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::uint32_t at = fill[row_of[k]]++;
    sorted_[at] = ids[k];
    xs_[at] = x_of[k];
  }
  for (std::size_t r = 0; r < rows; ++r) {
    // Insertion sort by x: rows hold a few dozen points and arrive nearly sorted.
    for (std::uint32_t i = row_start_[r] + 1; i < row_start_[r + 1]; ++i) {
      const std::uint16_t x = xs_[i];
      const int id = sorted_[i];
      std::uint32_t j = i;
      for (; j > row_start_[r] && xs_[j - 1] > x; --j) {
        xs_[j] = xs_[j - 1];
        sorted_[j] = sorted_[j - 1];
      }
      xs_[j] = x;
      sorted_[j] = id;
    }
  }
}

std::vector<std::vector<int>> cellClusters(const Cloud& cloud, const std::vector<int>& indices, float tolerance,
                                           int min_size, int max_size) {
  return cellClustersWhere(cloud, indices, tolerance, min_size, max_size, [](int, int) { return true; });
}

}  // namespace rasor
