#include "core/segmentation/segmentation.h"

#include "core/common/two_threads.h"

namespace rasor {

const char* toString(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::Object: return "object";
    case SegmentKind::Support: return "support";
    case SegmentKind::Background: return "background";
  }
  return "?";
}

std::size_t Segmentation::objectCount() const {
  std::size_t n = 0;
  for (const auto& s : segments) n += s.isObject() ? 1 : 0;
  return n;
}

double Segmentation::totalMs() const {
  double t = 0;
  for (const auto& s : timings) t += s.ms;
  return t;
}

void Segmentation::finalizeLabels(std::size_t n) {
  // The two label images are independent: one thread each, both visiting the segments in order,
  // so a point in two segments takes the later one's labels.
  std::size_t points = 0;
  for (const auto& s : segments) points += s.indices.size();
  inTwoParts(points >= 100000, [&](int part) {
    std::vector<std::uint32_t>& image = part == 0 ? segment_labels : labels;
    image.assign(n, 0);
    std::uint32_t label = 0;
    for (const auto& s : segments) {
      if (part == 1 && !s.isObject()) continue;
      ++label;
      for (int i : s.indices)
        if (i >= 0 && static_cast<std::size_t>(i) < n) image[i] = label;
    }
  });
}

}  // namespace rasor
