#pragma once
/// Test helper shared by the segmenter tests: which predicted label covers each ground-truth
/// object, and how much of it.
#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace rasor::test {

/// Per ground-truth object id (non-zero entries of `gt`): the predicted label covering most of
/// its points and the share of its points it covers (0..1). gt and pred are per point, same size.
inline std::map<std::uint32_t, std::pair<std::uint32_t, double>> dominantLabels(const std::vector<std::uint32_t>& gt,
                                                                               const std::vector<std::uint32_t>& pred) {
  std::map<std::uint32_t, std::map<std::uint32_t, int>> counts;
  std::map<std::uint32_t, int> sizes;
  for (std::size_t i = 0; i < gt.size() && i < pred.size(); ++i)
    if (gt[i]) {
      ++counts[gt[i]][pred[i]];
      ++sizes[gt[i]];
    }
  std::map<std::uint32_t, std::pair<std::uint32_t, double>> out;
  for (const auto& [g, c] : counts) {
    const auto best = std::max_element(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    out[g] = {best->first, double(best->second) / sizes[g]};
  }
  return out;
}

}  // namespace rasor::test
