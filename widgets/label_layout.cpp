#include "widgets/label_layout.h"

#include <QCoreApplication>

#include <algorithm>
#include <tuple>

namespace rasor {

std::vector<TextLabel> mergeLabels(const std::vector<PickLabel>& picks, const std::vector<TextLabel>& recognised,
                                   float same_segment_m) {
  // Closest pairs first, so a recognition goes to the pick of its own segment even when another
  // pick earlier in the list is also within reach.
  std::vector<std::tuple<float, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < picks.size(); ++i)
    for (std::size_t k = 0; k < recognised.size(); ++k) {
      const float d = (recognised[k].position - picks[i].position).length();
      if (d < same_segment_m) pairs.emplace_back(d, i, k);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> taken_by(picks.size(), -1);
  std::vector<bool> used(recognised.size(), false);
  for (const auto& [d, i, k] : pairs) {
    if (taken_by[i] >= 0 || used[k]) continue;
    taken_by[i] = static_cast<int>(k);
    used[k] = true;
  }
  std::vector<TextLabel> out;
  for (std::size_t k = 0; k < recognised.size(); ++k)
    if (!used[k]) out.push_back(recognised[k]);
  for (std::size_t i = 0; i < picks.size(); ++i) {
    QString text = QString("%1. %2").arg(picks[i].number).arg(picks[i].name);
    if (taken_by[i] >= 0) {
      const QString& seen = recognised[static_cast<std::size_t>(taken_by[i])].text;
      if (seen != picks[i].name)
        text += QString::fromUtf8(" \u00B7 ") + QCoreApplication::translate("rasor", "seen %1").arg(seen);
    }
    out.push_back({picks[i].position, text});
  }
  return out;
}

}  // namespace rasor
