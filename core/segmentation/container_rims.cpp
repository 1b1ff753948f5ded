#include "core/segmentation/container_rims.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/geometry/circle_fit.h"
#include "core/geometry/hull.h"
#include "core/segmentation/furniture_panels.h"

namespace rasor {

int joinContainerRims(const Cloud& cloud, const std::vector<Eigen::Vector4f>& supports, VoxelSegments& segments,
                      Diagnostics& diagnostics) {
  const auto up = std::find_if(supports.begin(), supports.end(), [](const Eigen::Vector4f& p) { return facesSensorUp(p); });
  if (up == supports.end()) return 0;
  const PlaneFrame frame(*up);
  std::vector<int> objects;
  for (std::size_t s = 0; s < segments.size(); ++s)
    if (segments[s].kind == SegmentKind::Object && segments[s].voxels.size() >= 3) objects.push_back(static_cast<int>(s));
  if (objects.size() < 2) return 0;

  // Per object: top and median height above the support, and its rim, the voxels within
  // kRimBand of the top, projected onto the support.
  struct Shape {
    float top = -INFINITY, median = 0;
    std::vector<Eigen::Vector2f> uv, rim;  ///< every voxel projected; the rim's
  };
  std::vector<Shape> shape(segments.size());
  for (int s : objects) {
    Shape& sh = shape[s];
    std::vector<float> h;
    for (int v : segments[s].voxels) {
      const Eigen::Vector3f p = cloud.points[v].getVector3fMap();
      h.push_back(frame.height(p));
      sh.uv.push_back(frame.project(p));
    }
    sh.top = *std::max_element(h.begin(), h.end());
    for (std::size_t k = 0; k < h.size(); ++k)
      if (h[k] >= sh.top - kRimBand) sh.rim.push_back(sh.uv[k]);
    std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
    sh.median = h[h.size() / 2];
  }

  // Smallest candidates first, each into the larger one whose rim continues its own best.
  std::sort(objects.begin(), objects.end(), [&](int a, int b) {
    return segments[a].voxels.size() != segments[b].voxels.size() ? segments[a].voxels.size() < segments[b].voxels.size()
                                                                     : a < b;
  });
  std::vector<int> into(segments.size(), -1);
  int joined = 0;
  for (int b : objects) {
    const Shape& B = shape[b];
    if (B.rim.size() < kRimMinVoxels) continue;
    int best = -1;
    double best_rms = kRimRms;
    for (int a : objects) {
      const Shape& A = shape[a];
      if (a == b || into[a] >= 0 || segments[a].voxels.size() <= segments[b].voxels.size()) continue;
      if (A.rim.size() < kRimMinVoxels || std::abs(A.top - B.top) > kRimHeight || A.top - A.median < kRimDepth) continue;
      // One circle through both rims, centred on their mean for the fit's conditioning.
      Eigen::Vector2d mean(0, 0);
      for (const auto* r : {&A.rim, &B.rim})
        for (const auto& q : *r) mean += q.cast<double>();
      mean /= double(A.rim.size() + B.rim.size());
      KasaCircleFit fit;
      for (const auto* r : {&A.rim, &B.rim})
        for (const auto& q : *r) fit.add(q.x() - mean.x(), q.y() - mean.y());
      Eigen::Vector2d c;
      double r2 = 0;
      if (!fit.solve(c, r2)) continue;
      const double radius = std::sqrt(r2);
      if (radius > kRimMaxRadius) continue;
      // Both rims are thin arcs on it, not faces (nearly every rim voxel near the circle, hardly
      // any in its middle: a box's or a can's flat top fills it), on opposite sides of it (the
      // far rim above the inside, the near rim above the outer wall: mean directions from the
      // centre at least 90 deg apart).
      double worst = 0;
      Eigen::Vector2d dir[2] = {{0, 0}, {0, 0}};
      int side = 0;
      std::size_t middle = 0, off = 0;
      for (const auto* r : {&A.rim, &B.rim}) {
        double ss = 0;
        for (const auto& q : *r) {
          const Eigen::Vector2d d = q.cast<double>() - mean - c;
          const double e = d.norm() - radius;
          ss += e * e;
          middle += d.norm() < kRimMiddle * radius;
          off += std::abs(e) > kRimOff;
          dir[side] += d.normalized();
        }
        worst = std::max(worst, std::sqrt(ss / r->size()));
        ++side;
      }
      const double n = double(A.rim.size() + B.rim.size());
      if (middle > kRimStray * n || off > kRimStray * n) continue;
      // Everything of both lies under the rim: the inside within it, the outer wall below it
      // at most a wall's thickness further out (a bowl narrows downwards, a cup goes straight).
      std::size_t outside = 0;
      for (const auto* all : {&A.uv, &B.uv})
        for (const auto& q : *all) outside += (q.cast<double>() - mean - c).norm() > radius + kRimOff;
      if (outside > kRimStray * double(A.uv.size() + B.uv.size())) continue;
      if (dir[0].normalized().dot(dir[1].normalized()) > 0) continue;
      if (worst < best_rms) best_rms = worst, best = a;
    }
    if (best < 0) continue;
    into[b] = best;
    ++joined;
  }
  if (!joined) return 0;
  // A candidate joined into one that joined another in turn goes where that one went.
  std::vector<std::vector<int>> added(segments.size());
  for (std::size_t b = 0; b < segments.size(); ++b)
    if (into[b] >= 0) {
      int root = into[b];
      while (into[root] >= 0) root = into[root];
      added[root].insert(added[root].end(), segments[b].voxels.begin(), segments[b].voxels.end());
    }
  for (std::size_t s = 0; s < segments.size(); ++s)
    segments[s].voxels.insert(segments[s].voxels.end(), added[s].begin(), added[s].end());
  VoxelSegments kept;
  for (std::size_t s = 0; s < segments.size(); ++s)
    if (into[s] < 0) kept.push_back(std::move(segments[s]));
  segments = std::move(kept);
  diagnostics.notes.push_back(std::to_string(joined) + (joined == 1 ? " container wall" : " container walls") +
                              " joined to the inside");
  return joined;
}

}  // namespace rasor
