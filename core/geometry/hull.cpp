#include "core/geometry/hull.h"

#include <algorithm>
#include <cmath>

namespace rasor {

PlaneFrame::PlaneFrame(const Eigen::Vector4f& c) {
  Eigen::Vector3f n = c.head<3>();
  const float len = n.norm();
  if (!(len > 0.f)) return;
  normal_ = n / len;
  offset_ = c[3] / len;
  // Rotation about e_n x e_y by acos(e_n . e_y); FromTwoVectors also copes with n = -e_y.
  rotation_ = Eigen::Quaternionf::FromTwoVectors(normal_, Eigen::Vector3f::UnitY()).toRotationMatrix();
}

namespace {

constexpr float kFar = 1e20f;

/// Felzenszwalb-Huttenlocher 1-D squared distance transform of f (length n) into d.
void distance1d(const float* f, int n, float* d, int* v, float* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -kFar;
  z[1] = kFar;
  for (int q = 1; q < n; ++q) {
    float s = ((f[q] + float(q) * q) - (f[v[k]] + float(v[k]) * v[k])) / (2.f * q - 2.f * v[k]);
    while (s <= z[k] && k > 0) {
      --k;
      s = ((f[q] + float(q) * q) - (f[v[k]] + float(v[k]) * v[k])) / (2.f * q - 2.f * v[k]);
    }
    if (s <= z[k]) {  // k == 0: q dominates everything before it
      v[0] = q;
      z[0] = -kFar;
      z[1] = kFar;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kFar;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float dq = float(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

/// Exact squared Euclidean distance (in cells) from every cell to the nearest cell with
/// src == value.
std::vector<float> distanceTo(const std::vector<std::uint8_t>& src, std::uint8_t value, int w, int h) {
  std::vector<float> g(src.size());
  for (std::size_t i = 0; i < src.size(); ++i) g[i] = src[i] == value ? 0.f : kFar;
  const int n = std::max(w, h);
  std::vector<float> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) f[y] = g[static_cast<std::size_t>(y) * w + x];
    distance1d(f.data(), h, d.data(), v.data(), z.data());
    for (int y = 0; y < h; ++y) g[static_cast<std::size_t>(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {
    float* row = g.data() + static_cast<std::size_t>(y) * w;
    std::copy(row, row + w, f.begin());
    distance1d(f.data(), w, d.data(), v.data(), z.data());
    std::copy(d.begin(), d.begin() + w, row);
  }
  return g;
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

namespace rasor {

namespace {
float cross2(const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

std::vector<Eigen::Vector2f> convexHull2d(std::vector<Eigen::Vector2f> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2f> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double polygonArea(const std::vector<Eigen::Vector2f>& poly) {
  double a = 0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    a += static_cast<double>(poly[j].x()) * poly[i].y() - static_cast<double>(poly[i].x()) * poly[j].y();
  return poly.size() < 3 ? 0.0 : 0.5 * a;
}

double convexIntersectionArea(const std::vector<Eigen::Vector2f>& a, const std::vector<Eigen::Vector2f>& b) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  std::vector<Eigen::Vector2f> out = a, in;
  for (std::size_t i = 0; i < b.size() && !out.empty(); ++i) {
    const Eigen::Vector2f& c0 = b[i];
    const Eigen::Vector2f& c1 = b[(i + 1) % b.size()];
    in.swap(out);
    out.clear();
    for (std::size_t j = 0; j < in.size(); ++j) {
      const Eigen::Vector2f& p = in[j];
      const Eigen::Vector2f& q = in[(j + 1) % in.size()];
      const float sp = cross2(c0, c1, p), sq = cross2(c0, c1, q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  return std::abs(polygonArea(out));
}

}  // namespace rasor
