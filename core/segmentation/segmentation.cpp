#include "core/segmentation/segmentation.h"

#include <exception>
#include <omp.h>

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
  // so a point in two segments takes the later one's labels. An exception may not leave an
  // OpenMP region: each section keeps its own, rethrown after both.
  std::size_t points = 0;
  for (const auto& s : segments) points += s.indices.size();
  std::exception_ptr failed[2];
#pragma omp parallel sections num_threads(2) if (points >= 100000 && omp_get_max_threads() > 1)
  {
#pragma omp section
    try {
      segment_labels.assign(n, 0);
      std::uint32_t seg = 0;
      for (const auto& s : segments) {
        ++seg;
        for (int i : s.indices)
          if (i >= 0 && static_cast<std::size_t>(i) < n) segment_labels[i] = seg;
      }
    } catch (...) {
      failed[0] = std::current_exception();
    }
#pragma omp section
    try {
      labels.assign(n, 0);
      std::uint32_t obj = 0;
      for (const auto& s : segments) {
        if (!s.isObject()) continue;
        ++obj;
        for (int i : s.indices)
          if (i >= 0 && static_cast<std::size_t>(i) < n) labels[i] = obj;
      }
    } catch (...) {
      failed[1] = std::current_exception();
    }
  }
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace rasor
