#include "core/geometry/cell_index.h"

#include <algorithm>

namespace rasor {

CellIndex::CellIndex(const Cloud& cloud, const std::vector<int>& indices_in, float cell, std::size_t max_cells)
    : cloud_(cloud) {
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
  next_.assign(cloud.size(), -1);
  if (ids.empty()) return;
  Eigen::Vector3f lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (int i : ids) {
    const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  cell_ = std::max(cell, 1e-4f);
  const Eigen::Vector3f ext = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-6f));
  // Grow the cell until the dense grid fits the budget (the product shrinks by 8 per doubling).
  for (;;) {
    const double cells = (std::floor(ext.x() / cell_) + 1) * (std::floor(ext.y() / cell_) + 1) * (std::floor(ext.z() / cell_) + 1);
    if (cells <= static_cast<double>(max_cells)) break;
    cell_ *= 1.5f;
  }
  inv_ = 1.f / cell_;
  origin_ = lo;
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor(ext[a] * inv_)) + 1;
  head_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2], -1);
  // Insert in reverse so each cell's list runs in ascending index order.
  for (auto it = ids.rbegin(); it != ids.rend(); ++it) {
    const auto& p = cloud.points[*it];
    const int x = std::min(dims_[0] - 1, std::max(0, coord(p.x, 0)));
    const int y = std::min(dims_[1] - 1, std::max(0, coord(p.y, 1)));
    const int z = std::min(dims_[2] - 1, std::max(0, coord(p.z, 2)));
    int& h = head_[(static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x];
    next_[*it] = h;
    h = *it;
  }
}

std::vector<std::vector<int>> cellClusters(const Cloud& cloud, const std::vector<int>& indices, float tolerance,
                                           int min_size, int max_size) {
  return cellClustersWhere(cloud, indices, tolerance, min_size, max_size, [](int, int) { return true; });
}

}  // namespace rasor
