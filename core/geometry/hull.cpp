#include "core/geometry/hull.h"

#include <algorithm>
#include <cmath>

#include "core/common/rotation.h"

namespace rasor {

PlaneFrame::PlaneFrame(const Eigen::Vector4f& c) {
  Eigen::Vector3f n = c.head<3>();
  const float len = n.norm();
  if (!(len > 0.f)) return;
  normal_ = n / len;
  offset_ = c[3] / len;
  // Rotation about e_n x e_y by acos(e_n . e_y); FromTwoVectors also copes with n = -e_y.
  rotation_ = rotationBetween(normal_, Eigen::Vector3f::UnitY());
}

namespace {

constexpr float kFar = 1e20f;

/// Squared chamfer distance (in cells; 3 x 3 mask with weights 1 and sqrt 2, so within 8 % of
/// Euclidean: the discs are octagons) from every cell to the nearest cell with src == value.
/// Two raster passes, no divisions: the morphology on a table-sized hull costs well under a
/// millisecond.
std::vector<float> distanceTo(const std::vector<std::uint8_t>& src, std::uint8_t value, int w, int h) {
  constexpr float kDiag = 1.41421356f;
  std::vector<float> d(src.size());
  for (std::size_t i = 0; i < src.size(); ++i) d[i] = src[i] == value ? 0.f : kFar;
  for (int y = 0; y < h; ++y) {
    float* row = d.data() + static_cast<std::size_t>(y) * w;
    const float* up = y > 0 ? row - w : nullptr;
    for (int x = 0; x < w; ++x) {
      float v = row[x];
      if (v == 0.f) continue;
      if (x > 0) v = std::min(v, row[x - 1] + 1.f);
      if (up) {
        v = std::min(v, up[x] + 1.f);
        if (x > 0) v = std::min(v, up[x - 1] + kDiag);
        if (x + 1 < w) v = std::min(v, up[x + 1] + kDiag);
      }
      row[x] = v;
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    float* row = d.data() + static_cast<std::size_t>(y) * w;
    const float* down = y + 1 < h ? row + w : nullptr;
    for (int x = w - 1; x >= 0; --x) {
      float v = row[x];
      if (v == 0.f) continue;
      if (x + 1 < w) v = std::min(v, row[x + 1] + 1.f);
      if (down) {
        v = std::min(v, down[x] + 1.f);
        if (x + 1 < w) v = std::min(v, down[x + 1] + kDiag);
        if (x > 0) v = std::min(v, down[x - 1] + kDiag);
      }
      row[x] = v;
    }
  }
  for (float& v : d) v = v >= kFar ? kFar : v * v;
  return d;
}

}  // namespace

GridHull::GridHull(const std::vector<Eigen::Vector2f>& surface, const std::vector<Eigen::Vector2f>& over,
                   const std::vector<Eigen::Vector2f>& under, const HullOptions& o) {
  if (surface.empty()) return;
  Eigen::Vector2f lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const auto& p : surface) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!lo.allFinite() || !hi.allFinite()) return;
  const float alpha = std::max(o.alpha, 0.f);
  const float extension = std::max(o.extension, 0.f);
  const float margin = std::max(o.margin, 0.f);
  const float reach = extension + std::max(margin, o.max_distance);
  lo.array() -= reach;
  hi.array() += reach;
  resolution_ = std::max(o.resolution, 1e-4f);
  int pad = 0;
  for (;;) {
    pad = static_cast<int>(std::ceil(alpha / resolution_)) + 2;  // room for the dilation
    const double w = std::floor((hi.x() - lo.x()) / resolution_) + 1 + 2 * pad;
    const double h = std::floor((hi.y() - lo.y()) / resolution_) + 1 + 2 * pad;
    if (w * h <= static_cast<double>(o.max_cells)) break;
    resolution_ *= 1.5f;
  }
  inv_ = 1.f / resolution_;
  origin_ = lo - Eigen::Vector2f::Constant(pad * resolution_);
  width_ = static_cast<int>(std::floor((hi.x() - lo.x()) * inv_)) + 1 + 2 * pad;
  height_ = static_cast<int>(std::floor((hi.y() - lo.y()) * inv_)) + 1 + 2 * pad;
  const std::size_t cells = static_cast<std::size_t>(width_) * height_;
  auto cell_of = [&](const Eigen::Vector2f& p) -> long {
    const int x = static_cast<int>(std::floor((p.x() - origin_.x()) * inv_));
    const int y = static_cast<int>(std::floor((p.y() - origin_.y()) * inv_));
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return -1;
    return static_cast<long>(y) * width_ + x;
  };
  mask_.assign(cells, 0);
  for (const auto& p : surface) {
    const long i = cell_of(p);
    if (i >= 0) mask_[i] = 1;
  }

  const float r = alpha * inv_;
  if (r > 0.f) {
    // Closing = dilation then erosion with the same disc, both from exact distance transforms.
    const float r2 = r * r;
    const auto to_occupied = distanceTo(mask_, 1, width_, height_);
    for (std::size_t i = 0; i < cells; ++i) mask_[i] = to_occupied[i] <= r2 ? 1 : 0;
    const auto to_empty = distanceTo(mask_, 0, width_, height_);
    for (std::size_t i = 0; i < cells; ++i) mask_[i] = to_empty[i] > r2 ? 1 : 0;
  }

  if (extension > 0.f && !over.empty()) {
    // Candidate cells: under something above the surface, with nothing seen below its level
    // (both marks widened by one cell, since voxel footprints do not tile the grid).
    std::vector<std::uint8_t> mark(cells, 0);  // bit 0: over, bit 1: under
    auto stamp = [&](const std::vector<Eigen::Vector2f>& pts, std::uint8_t bit) {
      for (const auto& p : pts) {
        const int x = static_cast<int>(std::floor((p.x() - origin_.x()) * inv_));
        const int y = static_cast<int>(std::floor((p.y() - origin_.y()) * inv_));
        for (int yy = std::max(0, y - 1); yy <= std::min(height_ - 1, y + 1); ++yy)
          for (int xx = std::max(0, x - 1); xx <= std::min(width_ - 1, x + 1); ++xx)
            mark[static_cast<std::size_t>(yy) * width_ + xx] |= bit;
      }
    };
    stamp(over, 1);
    stamp(under, 2);
    const float e2 = (extension * inv_) * (extension * inv_);
    const auto to_hull = distanceTo(mask_, 1, width_, height_);
    std::vector<int> stack;
    for (std::size_t i = 0; i < cells; ++i)
      if (mask_[i]) stack.push_back(static_cast<int>(i));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % width_, y = i / width_;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= width_ || yy >= height_) continue;
          const std::size_t j = static_cast<std::size_t>(yy) * width_ + xx;
          if (mask_[j] || mark[j] != 1 || to_hull[j] > e2) continue;
          mask_[j] = 1;
          stack.push_back(static_cast<int>(j));
        }
    }
  }

  if (o.fill_holes) {
    // Empty cells not 4-connected to the border are holes.
    std::vector<std::uint8_t> outside(cells, 0);
    std::vector<int> stack;
    auto push = [&](int x, int y) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      if (!mask_[i] && !outside[i]) {
        outside[i] = 1;
        stack.push_back(static_cast<int>(i));
      }
    };
    for (int x = 0; x < width_; ++x) { push(x, 0); push(x, height_ - 1); }
    for (int y = 0; y < height_; ++y) { push(0, y); push(width_ - 1, y); }
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % width_, y = i / width_;
      if (x > 0) push(x - 1, y);
      if (x + 1 < width_) push(x + 1, y);
      if (y > 0) push(x, y - 1);
      if (y + 1 < height_) push(x, y + 1);
    }
    for (std::size_t i = 0; i < cells; ++i) mask_[i] = outside[i] ? 0 : 1;
  }
  core_cells_ = static_cast<std::size_t>(std::count(mask_.begin(), mask_.end(), 1));
  if (margin > 0.f || o.max_distance > 0.f) {
    const float m = margin * inv_;
    const auto to_hull = distanceTo(mask_, 1, width_, height_);
    if (o.max_distance > 0.f) {
      distance_.resize(cells);
      for (std::size_t i = 0; i < cells; ++i) distance_[i] = std::sqrt(to_hull[i]) * resolution_;
    }
    if (margin > 0.f)
      for (std::size_t i = 0; i < cells; ++i) mask_[i] = to_hull[i] <= m * m ? 1 : 0;
  }
  cells_ = static_cast<std::size_t>(std::count(mask_.begin(), mask_.end(), 1));
}

std::vector<std::vector<Eigen::Vector2f>> GridHull::rings() const {
  std::vector<std::vector<Eigen::Vector2f>> out;
  if (cells_ == 0) return out;
  const int vw = width_ + 1;
  auto on = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < width_ && y < height_ && mask_[static_cast<std::size_t>(y) * width_ + x];
  };
  // Directed boundary edges between grid corners with the hull on their left; a corner has at
  // most two outgoing edges (two cells touching diagonally).
  struct Edge {
    int from, to, dir;  // dir: 0 +x, 1 +y, 2 -x, 3 -y
  };
  std::vector<Edge> edges;
  std::vector<int> out_edges(static_cast<std::size_t>(vw) * (height_ + 1) * 2, -1);
  auto vid = [&](int x, int y) { return y * vw + x; };
  auto add = [&](int x0, int y0, int x1, int y1, int dir) {
    const int from = vid(x0, y0);
    const int e = static_cast<int>(edges.size());
    edges.push_back({from, vid(x1, y1), dir});
    int* slot = &out_edges[static_cast<std::size_t>(from) * 2];
    slot[slot[0] < 0 ? 0 : 1] = e;
  };
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      if (!on(x, y)) continue;
      if (!on(x, y - 1)) add(x, y, x + 1, y, 0);
      if (!on(x + 1, y)) add(x + 1, y, x + 1, y + 1, 1);
      if (!on(x, y + 1)) add(x + 1, y + 1, x, y + 1, 2);
      if (!on(x - 1, y)) add(x, y + 1, x, y, 3);
    }
  std::vector<std::uint8_t> used(edges.size(), 0);
  for (std::size_t start = 0; start < edges.size(); ++start) {
    if (used[start]) continue;
    std::vector<Eigen::Vector2f> ring;
    int e = static_cast<int>(start);
    int prev_dir = -1;
    while (e >= 0 && !used[e]) {
      used[e] = 1;
      const Edge& ed = edges[e];
      if (ed.dir != prev_dir) {
        const int x = ed.from % vw, y = ed.from / vw;
        ring.emplace_back(origin_.x() + x * resolution_, origin_.y() + y * resolution_);
      }
      prev_dir = ed.dir;
      // At a diagonal corner take the right turn, which keeps diagonal neighbours apart.
      const int* slot = &out_edges[static_cast<std::size_t>(ed.to) * 2];
      int next = -1;
      for (int s = 0; s < 2; ++s) {
        const int c = slot[s];
        if (c < 0 || used[c]) continue;
        if (next < 0 || edges[c].dir == (ed.dir + 3) % 4) next = c;
      }
      e = next;
    }
    // The first vertex is redundant when the ring closes on a straight run.
    if (ring.size() >= 3 && edges[start].dir == prev_dir) ring.erase(ring.begin());
    if (ring.size() >= 3) out.push_back(std::move(ring));
  }
  return out;
}

bool insideRings(const std::vector<std::vector<Eigen::Vector2f>>& rings, const Eigen::Vector2f& p) {
  bool inside = false;
  for (const auto& ring : rings) {
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2f& a = ring[i];
      const Eigen::Vector2f& b = ring[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
        inside = !inside;
    }
  }
  return inside;
}

}  // namespace rasor
