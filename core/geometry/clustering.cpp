#include "core/geometry/clustering.h"

#include <algorithm>
#include <cmath>

namespace rasor {

RadiusGrid::RadiusGrid(const Cloud& cloud, const std::vector<int>& indices, float radius)
    : cloud_(cloud), radius_(std::max(radius, 1e-4f)), inv_(1.f / radius_), r2_(radius_ * radius_) {
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(indices.size());
  for (int i : indices) {
    const auto& p = cloud.points[i];
    keyed.emplace_back(key(cellCoord(p.x), cellCoord(p.y), cellCoord(p.z)), i);
  }
  std::sort(keyed.begin(), keyed.end());
  sorted_.resize(keyed.size());
  cells_.reserve(keyed.size() / 2 + 1);
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    sorted_[k] = keyed[k].second;
    auto [it, inserted] = cells_.try_emplace(keyed[k].first, static_cast<int>(k), static_cast<int>(k) + 1);
    if (!inserted) it->second.second = static_cast<int>(k) + 1;
  }
}

std::vector<std::vector<int>> euclideanClusters(const Cloud& cloud, const std::vector<int>& indices_in, float tolerance,
                                                int min_size, int max_size) {
  std::vector<int> indices = indices_in;
  if (indices.empty())
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (std::isfinite(cloud.points[i].x) && std::isfinite(cloud.points[i].y) && std::isfinite(cloud.points[i].z))
        indices.push_back(static_cast<int>(i));
  std::sort(indices.begin(), indices.end());
  std::vector<std::vector<int>> clusters;
  if (indices.empty()) return clusters;
  RadiusGrid grid(cloud, indices, tolerance);
  std::vector<char> member(cloud.size(), 0), done(cloud.size(), 0);
  for (int i : indices) member[i] = 1;
  std::vector<int> queue;
  for (int seed : indices) {
    if (done[seed]) continue;
    queue.clear();
    queue.push_back(seed);
    done[seed] = 1;
    for (std::size_t h = 0; h < queue.size(); ++h)
      grid.forNeighbours(queue[h], [&](int j) {
        if (member[j] && !done[j]) {
          done[j] = 1;
          queue.push_back(j);
        }
      });
    const int n = static_cast<int>(queue.size());
    if (n >= min_size && n <= max_size) {
      std::sort(queue.begin(), queue.end());
      clusters.push_back(queue);
    }
  }
  return clusters;
}

}  // namespace rasor
