#pragma once
/// Euclidean clustering and fixed-radius neighbour search on a uniform hash grid. For the
/// radii RASOR uses (1-15 cm on voxelized clouds) a grid with cell = radius beats a k-d tree:
/// building is O(n) and every query reads 27 cells.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/common/point_types.h"

namespace rasor {

/// Fixed-radius neighbour index over a subset of a cloud.
class RadiusGrid {
 public:
  /// @param radius neighbourhood radius (m), also the cell edge
  RadiusGrid(const Cloud& cloud, const std::vector<int>& indices, float radius);
  /// Calls f(j) for every indexed point j (cloud index) within `radius` of point i (excluding i).
  template <typename F>
  void forNeighbours(int i, F&& f) const {
    const auto& p = cloud_.points[i];
    const int cx = cellCoord(p.x), cy = cellCoord(p.y), cz = cellCoord(p.z);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (int k = it->second.first; k < it->second.second; ++k) {
            const int j = sorted_[k];
            if (j == i) continue;
            const auto& q = cloud_.points[j];
            const float ddx = p.x - q.x, ddy = p.y - q.y, ddz = p.z - q.z;
            if (ddx * ddx + ddy * ddy + ddz * ddz <= r2_) f(j);
          }
        }
  }
  float radius() const { return radius_; }

 private:
  int cellCoord(float v) const { return static_cast<int>(std::floor(v * inv_)); }
  static std::uint64_t key(int x, int y, int z) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x) & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y) & 0x1FFFFF) << 21) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(z) & 0x1FFFFF));
  }
  const Cloud& cloud_;
  float radius_, inv_, r2_;
  std::vector<int> sorted_;
  std::unordered_map<std::uint64_t, std::pair<int, int>> cells_;
};

/// Euclidean clusters of `indices` (all finite points when empty): points closer than
/// `tolerance` (m) are connected. Clusters outside [min_size, max_size] are dropped. Clusters are
/// ordered by their smallest index, so the result is deterministic.
std::vector<std::vector<int>> euclideanClusters(const Cloud& cloud, const std::vector<int>& indices, float tolerance,
                                                int min_size, int max_size);

}  // namespace rasor
