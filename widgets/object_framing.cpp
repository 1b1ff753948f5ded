#include "widgets/object_framing.h"

#include <algorithm>
#include <cmath>

namespace rasor {

std::optional<ObjectBounds> objectBounds(const Cloud& cloud, const std::vector<std::uint32_t>& labels) {
  if (labels.size() != cloud.size()) return std::nullopt;
  ObjectBounds b;
  double sx = 0, sy = 0, sz = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (labels[i] == 0 || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const QVector3D q(p.x, p.y, p.z);
    if (b.points == 0) {
      b.lo = b.hi = q;
    } else {
      b.lo = QVector3D(std::min(b.lo.x(), q.x()), std::min(b.lo.y(), q.y()), std::min(b.lo.z(), q.z()));
      b.hi = QVector3D(std::max(b.hi.x(), q.x()), std::max(b.hi.y(), q.y()), std::max(b.hi.z(), q.z()));
    }
    sx += p.x;
    sy += p.y;
    sz += p.z;
    ++b.points;
  }
  if (b.points == 0) return std::nullopt;
  b.centroid = QVector3D(static_cast<float>(sx / b.points), static_cast<float>(sy / b.points),
                         static_cast<float>(sz / b.points));
  return b;
}

}  // namespace rasor
