#include "widgets/label_tracker.h"

#include <algorithm>
#include <map>
#include <set>

#include "core/scoring/hungarian.h"

namespace rasor {

std::vector<std::uint32_t> LabelTracker::track(const std::vector<std::uint32_t>& labels) {
  if (previous_.size() != labels.size() || labels.empty()) {
    previous_ = labels;
    return labels;
  }
  // Dense indices for the ids on both sides; scans have a few dozen segments.
  std::map<std::uint32_t, std::size_t> now_index, prev_index;
  for (std::uint32_t l : labels)
    if (l) now_index.emplace(l, 0);
  for (std::uint32_t l : previous_)
    if (l) prev_index.emplace(l, 0);
  std::vector<std::uint32_t> now_ids, prev_ids;
  for (auto& [id, i] : now_index) i = (now_ids.push_back(id), now_ids.size() - 1);
  for (auto& [id, i] : prev_index) i = (prev_ids.push_back(id), prev_ids.size() - 1);
  const std::size_t rows = now_ids.size(), cols = prev_ids.size();
  std::vector<double> inter(rows * cols, 0.0), now_size(rows, 0.0), prev_size(cols, 0.0);
  for (std::size_t p = 0; p < labels.size(); ++p) {
    const std::uint32_t a = labels[p], b = previous_[p];
    const std::size_t r = a ? now_index[a] : 0, c = b ? prev_index[b] : 0;
    if (a) now_size[r] += 1;
    if (b) prev_size[c] += 1;
    if (a && b) inter[r * cols + c] += 1;
  }
  std::map<std::uint32_t, std::uint32_t> colour;
  std::set<std::uint32_t> taken;
  if (rows && cols) {
    std::vector<double> iou(rows * cols, 0.0);
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t c = 0; c < cols; ++c) {
        const double i = inter[r * cols + c];
        iou[r * cols + c] = i > 0 ? i / (now_size[r] + prev_size[c] - i) : 0.0;
      }
    const std::vector<int> match = maxWeightAssignment(iou, rows, cols);
    for (std::size_t r = 0; r < rows; ++r) {
      const int c = match[r];
      if (c >= 0 && iou[r * cols + static_cast<std::size_t>(c)] >= kMinIou) {
        colour[now_ids[r]] = prev_ids[static_cast<std::size_t>(c)];
        taken.insert(prev_ids[static_cast<std::size_t>(c)]);
      }
    }
  }
  // New segments take the smallest ids that neither a match nor the previous frame uses, so a
  // vanished segment's colour does not reappear on an unrelated one right away.
  std::uint32_t next = 1;
  for (std::uint32_t id : now_ids) {
    if (colour.count(id)) continue;
    while (taken.count(next) || prev_index.count(next)) ++next;
    colour[id] = next;
    taken.insert(next);
  }
  std::vector<std::uint32_t> out(labels.size(), 0);
  for (std::size_t p = 0; p < labels.size(); ++p)
    if (labels[p]) out[p] = colour[labels[p]];
  previous_ = out;
  return out;
}

}  // namespace rasor
