#include "core/segmentation/segmentation.h"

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
  labels.assign(n, 0);
  segment_labels.assign(n, 0);
  std::uint32_t obj = 0, seg = 0;
  for (const auto& s : segments) {
    ++seg;
    const std::uint32_t o = s.isObject() ? ++obj : 0;
    for (int i : s.indices) {
      if (i < 0 || static_cast<std::size_t>(i) >= n) continue;
      segment_labels[i] = seg;
      if (o) labels[i] = o;
    }
  }
}

}  // namespace rasor
