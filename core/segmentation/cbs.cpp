#include "core/segmentation/cbs.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <numeric>
#include <sstream>

#include "core/common/hash.h"
#include "core/common/math.h"
#include "core/geometry/clustering.h"
#include "core/geometry/moments.h"
#include "core/geometry/plane.h"
#include "core/segmentation/factories.h"

namespace rasor {
namespace {

/// RANSAC hypotheses per support candidate: the table is most of its group, so the chance that
/// no sample is all inliers stays below 1e-4.
constexpr int kSupportIterations = 50;
/// A support whose normal is within 60 deg of up (|cos| above this) is horizontal.
constexpr float kHorizontalCos = 0.5f;
/// Growth of a support's footprint (m) for fragments torn off its edge.
constexpr float kFootprintGrowth = 0.05f;
/// Contact voxels each side of an edge needs before its convexity is judged.
constexpr std::size_t kMinEdgeContacts = 3;
/// With the colour guard, a convex edge between two colour regions must have at least this many
/// contact voxels on both sides together (about 8 cm of edge), not just a corner where two
/// boxes' faces meet.
constexpr int kGuardEdgeContacts = 16;

inline float dist2(const PointT& a, const PointT& b) {
  const float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

/// Squared RGB distance on the 0-255 scale.
inline int colour2(const PointT& a, const PointT& b) {
  const int dr = int(a.r) - int(b.r), dg = int(a.g) - int(b.g), db = int(a.b) - int(b.b);
  return dr * dr + dg * dg + db * db;
}

/// The voxel size (m) cbs' neighbourhood distances are set for; other grids scale them.
constexpr float kReferenceLeaf = 0.01f;

struct Neighbour {
  int j;     ///< voxel index
  float d2;  ///< squared distance (m^2)
};

/// Every voxel's neighbours within a fixed radius, built once and shared by all stages (region
/// growing, region adjacency, pool clustering, normals, edge patches), each filtering by its own
/// distance. Rows are stored in cell order for locality; row contents have a fixed order, so
/// everything built on them is deterministic.
class NeighbourGraph {
 public:
  NeighbourGraph(const Cloud& cloud, float radius);
  const Neighbour* begin(int i) const { return nbrs_.data() + offsets_[row_[i]]; }
  const Neighbour* end(int i) const { return nbrs_.data() + offsets_[row_[i] + 1]; }

 private:
  std::vector<int> row_;      ///< voxel -> row
  std::vector<int> offsets_;  ///< row -> first neighbour; one extra entry at the end
  std::vector<Neighbour> nbrs_;
};

NeighbourGraph::NeighbourGraph(const Cloud& cloud, float radius) {
  const int n = static_cast<int>(cloud.size());
  row_.resize(n);
  offsets_.assign(n + 1, 0);
  if (n == 0) return;
  radius = std::max(radius, 1e-4f);
  const float r2 = radius * radius;
  Eigen::Vector3f lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (const auto& p : cloud.points) {
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  const float inv = 1.f / radius;
  const Eigen::Vector3f span = (hi - lo) * inv;
  const double cells = (std::floor(double(span.x())) + 1) * (std::floor(double(span.y())) + 1) *
                       (std::floor(double(span.z())) + 1);
  if (cells > double(1 << 24)) {
    // Sparse, huge extent (no crop box): the hash grid, rows in voxel order.
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    RadiusGrid grid(cloud, all, radius);
    for (int i = 0; i < n; ++i) {
      row_[i] = i;
      grid.forNeighbours(i, [&](int j) { nbrs_.push_back({j, dist2(cloud.points[i], cloud.points[j])}); });
      offsets_[i + 1] = static_cast<int>(nbrs_.size());
    }
    return;
  }
  // Dense cell grid with cell edge = radius: counting sort by cell, then each query reads 9
  // contiguous runs of 3 cells. Positions are copied in cell order so the scan stays in cache, and
  // candidates are written unconditionally and kept by advancing the write pointer (no branch on
  // the distance test, which is a coin flip for the CPU).
  const int dx = int(span.x()) + 1, dy = int(span.y()) + 1, dz = int(span.z()) + 1;
  std::vector<int> cell_of(n);
  std::vector<int> start(static_cast<std::size_t>(dx) * dy * dz + 1, 0);
  for (int i = 0; i < n; ++i) {
    const auto& p = cloud.points[i];
    const int cx = std::min(dx - 1, int((p.x - lo.x()) * inv));
    const int cy = std::min(dy - 1, int((p.y - lo.y()) * inv));
    const int cz = std::min(dz - 1, int((p.z - lo.z()) * inv));
    cell_of[i] = (cz * dy + cy) * dx + cx;
    ++start[cell_of[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> sorted(n), cell_sorted(n);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = i;
  }
  std::vector<Eigen::Vector4f> pos(n);
  for (int k = 0; k < n; ++k) {
    const auto& p = cloud.points[sorted[k]];
    pos[k] = Eigen::Vector4f(p.x, p.y, p.z, 0.f);
    row_[sorted[k]] = k;
    cell_sorted[k] = cell_of[sorted[k]];
  }
  nbrs_.resize(static_cast<std::size_t>(n) * 16);
  std::size_t used = 0;
  const Eigen::Vector4f* P = pos.data();
  const int* S = sorted.data();
  const int* St = start.data();
  int ranges[18];
  for (int k = 0; k < n; ++k) {
    const int c = cell_sorted[k];
    const int cx = c % dx, cy = (c / dx) % dy, cz = c / (dx * dy);
    const int x0 = std::max(0, cx - 1), x1 = std::min(dx - 1, cx + 1);
    int runs = 0;
    std::size_t candidates = 0;
    for (int z = std::max(0, cz - 1); z <= std::min(dz - 1, cz + 1); ++z)
      for (int y = std::max(0, cy - 1); y <= std::min(dy - 1, cy + 1); ++y) {
        const int row = (z * dy + y) * dx;
        ranges[2 * runs] = St[row + x0];
        ranges[2 * runs + 1] = St[row + x1 + 1];
        candidates += static_cast<std::size_t>(ranges[2 * runs + 1] - ranges[2 * runs]);
        ++runs;
      }
    if (used + candidates > nbrs_.size()) nbrs_.resize(std::max(nbrs_.size() * 2, used + candidates));
    Neighbour* w = nbrs_.data() + used;
    const Eigen::Vector4f p = P[k];
    for (int r = 0; r < runs; ++r)
      for (int kk = ranges[2 * r], e = ranges[2 * r + 1]; kk < e; ++kk) {
        const float d2 = (P[kk] - p).squaredNorm();
        w->j = S[kk];
        w->d2 = d2;
        w += (d2 <= r2) & (kk != k);
      }
    used = static_cast<std::size_t>(w - nbrs_.data());
    offsets_[k + 1] = static_cast<int>(used);
  }
  nbrs_.resize(used);
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  /// Keeps the smaller id as root, so the result does not depend on the order of unions.
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;
  }
};

/// Least-squares plane and principal spreads of a set of voxels.
struct Shape {
  Eigen::Vector3f centroid{0, 0, 0};
  Eigen::Vector3f axes[3] = {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ()};  ///< by ascending spread; [0] = normal
  float spread[3] = {0, 0, 0};  ///< standard deviation along each axis (m)
};

Shape shapeOf(const Cloud& cloud, const std::vector<int>& idx) {
  Shape s;
  const Moments m = momentsOf(cloud, idx);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m.cov);
  s.centroid = m.mean.cast<float>();
  for (int k = 0; k < 3; ++k) {
    s.axes[k] = es.eigenvectors().col(k).cast<float>().normalized();
    s.spread[k] = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(k))));
  }
  return s;
}

/// Normal of a shape, oriented towards the sensor at the origin.
Eigen::Vector3f normalTowardsSensor(const Shape& s) {
  return s.axes[0].dot(s.centroid) > 0 ? Eigen::Vector3f(-s.axes[0]) : s.axes[0];
}

struct SupportPlane {
  Shape shape;
  /// Footprint along axes[1] and axes[2], relative to the centroid (m).
  float lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
};

/// Stage 1: breadth-first region growing from the lowest unassigned voxel. Returns the number of
/// regions; `region` gets each voxel's region.
int growRegions(const Cloud& cloud, const NeighbourGraph& graph, float distance, double colour_threshold,
                std::vector<int>& region) {
  const int n = static_cast<int>(cloud.size());
  const float d2max = distance * distance;
  // colour2 is an integer, so "< threshold^2" is "<= ceil(threshold^2) - 1".
  const int c2max = static_cast<int>(std::ceil(colour_threshold * colour_threshold)) - 1;
  region.assign(n, -1);
  int regions = 0;
  std::vector<int> queue;
  queue.reserve(n);
  for (int s = 0; s < n; ++s) {
    if (region[s] >= 0) continue;
    const int id = regions++;
    region[s] = id;
    queue.clear();
    queue.push_back(s);
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const int q = queue[h];
      const PointT& pq = cloud.points[q];
      for (const Neighbour* nb = graph.begin(q); nb != graph.end(q); ++nb) {
        if (region[nb->j] >= 0 || nb->d2 > d2max || colour2(pq, cloud.points[nb->j]) > c2max) continue;
        region[nb->j] = id;
        queue.push_back(nb->j);
      }
    }
  }
  return regions;
}

/// Stage 2: merging and refinement. Regions touch when a voxel of one lies within
/// `region_distance` of a voxel of the other. Touching regions whose mean colours differ by less
/// than the threshold are joined; means are recomputed and the step repeats until nothing joins.
/// Every round decides all pairs on that round's statistics before joining any, so the order of
/// the pairs cannot change the outcome.
UnionFind mergeRegions(const Cloud& cloud, const NeighbourGraph& graph, const std::vector<int>& region, int regions,
                       float region_distance, double colour_threshold) {
  const int n = static_cast<int>(cloud.size());
  std::vector<int> size(regions, 0);
  std::vector<Eigen::Vector3d> colour_sum(regions, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i) {  // region statistics, once per region
    const PointT& p = cloud.points[i];
    ++size[region[i]];
    colour_sum[region[i]] += Eigen::Vector3d(p.r, p.g, p.b);
  }
  const float rd2 = region_distance * region_distance;
  std::vector<std::uint64_t> edges;
  for (int i = 0; i < n; ++i) {
    const int ri = region[i];
    for (const Neighbour* nb = graph.begin(i); nb != graph.end(i); ++nb) {
      const int rj = region[nb->j];
      if (nb->j < i || rj == ri || nb->d2 > rd2) continue;
      edges.push_back(static_cast<std::uint64_t>(std::min(ri, rj)) << 32 | static_cast<std::uint64_t>(std::max(ri, rj)));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  UnionFind uf(regions);
  const double t2 = colour_threshold * colour_threshold;
  std::vector<int> group_size(regions);
  std::vector<Eigen::Vector3d> group_colour(regions);
  std::vector<std::pair<int, int>> accepted;
  while (!edges.empty()) {
    std::fill(group_size.begin(), group_size.end(), 0);
    std::fill(group_colour.begin(), group_colour.end(), Eigen::Vector3d::Zero());
    for (int r = 0; r < regions; ++r) {
      const int g = uf.find(r);
      group_size[g] += size[r];
      group_colour[g] += colour_sum[r];
    }
    accepted.clear();
    for (std::uint64_t e : edges) {
      const int a = uf.find(static_cast<int>(e >> 32)), b = uf.find(static_cast<int>(e & 0xFFFFFFFFu));
      if (a == b) continue;
      const Eigen::Vector3d d = group_colour[a] / group_size[a] - group_colour[b] / group_size[b];
      if (d.squaredNorm() < t2) accepted.emplace_back(a, b);
    }
    if (accepted.empty()) break;
    for (const auto& [a, b] : accepted) uf.unite(a, b);
    std::size_t kept = 0;  // edges inside one group cannot join anything any more
    for (std::uint64_t e : edges)
      if (uf.find(static_cast<int>(e >> 32)) != uf.find(static_cast<int>(e & 0xFFFFFFFFu))) edges[kept++] = e;
    edges.resize(kept);
  }
  return uf;
}

/// Connected pieces of `members` (all with label[i] == want) over graph edges no longer than
/// `tolerance`; with normals, an edge also needs both voxel normals within acos(cos_facet).
std::vector<std::vector<int>> clusterPieces(const NeighbourGraph& graph, const std::vector<int>& members,
                                            const std::vector<int>& label, int want, float tolerance,
                                            const std::vector<Eigen::Vector3f>* normals, float cos_facet) {
  std::vector<std::vector<int>> out;
  const float t2 = tolerance * tolerance;
  std::vector<int> queue;
  std::vector<char> done(label.size(), 0);
  for (int seed : members) {
    if (done[seed]) continue;
    queue.clear();
    queue.push_back(seed);
    done[seed] = 1;
    for (std::size_t h = 0; h < queue.size(); ++h) {
      const int q = queue[h];
      for (const Neighbour* nb = graph.begin(q); nb != graph.end(q); ++nb) {
        const int j = nb->j;
        if (done[j] || label[j] != want || nb->d2 > t2) continue;
        if (normals) {
          const Eigen::Vector3f& nq = (*normals)[q];
          const Eigen::Vector3f& nj = (*normals)[j];
          if (nq.squaredNorm() > 0 && nj.squaredNorm() > 0 && nq.dot(nj) < cos_facet) continue;
        }
        done[j] = 1;
        queue.push_back(j);
      }
    }
    std::sort(queue.begin(), queue.end());
    out.push_back(queue);
  }
  return out;
}

/// Normals (towards the sensor) of the `members` voxels: least-squares plane of the voxels in
/// `mask` reachable in `hops` steps of at most `distance`. Such geodesic neighbourhoods do not
/// reach across depth gaps. Zero where fewer than four voxels are reachable.
std::vector<Eigen::Vector3f> voxelNormals(const Cloud& cloud, const NeighbourGraph& graph, const std::vector<int>& members,
                                          const std::vector<char>& mask, float distance, int hops) {
  const int n = static_cast<int>(cloud.size());
  std::vector<Eigen::Vector3f> normal(n, Eigen::Vector3f::Zero());
  std::vector<int> mark(n, -1), nb;
  const float d2 = distance * distance;
  for (int i : members) {
    nb.clear();
    nb.push_back(i);
    mark[i] = i;
    std::size_t head = 0;
    for (int h = 0; h < hops; ++h) {
      const std::size_t level_end = nb.size();
      for (; head < level_end; ++head) {
        const int q = nb[head];
        for (const Neighbour* e = graph.begin(q); e != graph.end(q); ++e) {
          if (!mask[e->j] || mark[e->j] == i || e->d2 > d2) continue;
          mark[e->j] = i;
          nb.push_back(e->j);
        }
      }
    }
    if (nb.size() < 4) continue;
    Eigen::Vector3f nv = shapeOf(cloud, nb).axes[0];
    if (nv.dot(cloud.points[i].getVector3fMap()) > 0) nv = -nv;
    normal[i] = nv;
  }
  return normal;
}

/// Segments between the stages, in output order.
struct Pieces {
  std::vector<std::vector<int>> segs;  ///< voxel indices per segment
  std::vector<SegmentKind> kind;
  std::vector<char> pooled;    ///< made of pool voxels only
  std::vector<int> colour_of;  ///< colour region (group) a segment was cut from; -1 pool
  std::size_t size() const { return segs.size(); }
  void add(std::vector<int> voxels, SegmentKind k, char from_pool, int colour) {
    segs.push_back(std::move(voxels));
    kind.push_back(k);
    pooled.push_back(from_pool);
    colour_of.push_back(colour);
  }
};

/// After stage 2: the voxels of each merged group in voxel order; groups below `min_segment`
/// voxels go to `pool` instead.
std::vector<std::vector<int>> mergedGroups(const std::vector<int>& region, UnionFind& uf, int regions, int min_segment,
                                           std::vector<int>& pool) {
  const int n = static_cast<int>(region.size());
  std::vector<int> group_index(regions, -1), group_total(regions, 0);
  for (int i = 0; i < n; ++i) ++group_total[uf.find(region[i])];
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < n; ++i) {
    const int g = uf.find(region[i]);
    if (group_total[g] < min_segment) {
      pool.push_back(i);
      continue;
    }
    if (group_index[g] < 0) {
      group_index[g] = static_cast<int>(groups.size());
      groups.emplace_back();
      groups.back().reserve(group_total[g]);
    }
    groups[group_index[g]].push_back(i);
  }
  return groups;
}

/// Stage 3: a large group that mostly lies on one wide plane is support (its plane inliers); the
/// rest of it (an object whose colour matched the table's) goes to the pool. Every group becomes
/// a piece; returns the support planes (also drawn as diagnostics).
std::vector<SupportPlane> findSupports(const Cloud& cloud, std::vector<std::vector<int>>& groups, const Eigen::Vector3f& up,
                                       const CbsConfig& c, std::vector<int>& pool, Pieces& pieces, Diagnostics& diag) {
  std::vector<SupportPlane> supports;
  std::vector<char> flag(cloud.size(), 0);
  for (auto& idx : groups) {
    if (static_cast<int>(idx.size()) >= c.support_min_size) {
      RansacOptions o;
      o.distance = c.support_margin;
      o.iterations = kSupportIterations;
      o.seed = c.seed;
      PlaneFit fit = ransacPlane(cloud, idx, o);
      const int inl = static_cast<int>(fit.inliers.size());
      if (inl >= c.support_min_size && inl >= c.support_inlier_ratio * double(idx.size())) {
        SupportPlane sp;
        sp.shape = shapeOf(cloud, fit.inliers);
        if (sp.shape.spread[1] >= c.support_min_extent) {
          for (int i : fit.inliers) {
            const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - sp.shape.centroid;
            const float u = d.dot(sp.shape.axes[1]), v = d.dot(sp.shape.axes[2]);
            sp.lo1 = std::min(sp.lo1, u);
            sp.hi1 = std::max(sp.hi1, u);
            sp.lo2 = std::min(sp.lo2, v);
            sp.hi2 = std::max(sp.hi2, v);
          }
          PlaneDiagnostic d;
          Eigen::Vector3f normal = sp.shape.axes[0];
          const bool horizontal = std::abs(normal.dot(up)) > kHorizontalCos;
          if (horizontal ? normal.dot(up) < 0 : normal.dot(sp.shape.centroid) > 0) normal = -normal;
          d.coefficients << normal, -normal.dot(sp.shape.centroid);
          d.inliers = inl;
          d.height = up.dot(sp.shape.centroid);
          diag.planes.push_back(d);
          supports.push_back(sp);
          for (int i : fit.inliers) flag[i] = 1;
          for (int i : idx)
            if (!flag[i]) pool.push_back(i);
          for (int i : fit.inliers) flag[i] = 0;
          pieces.add(std::move(fit.inliers), SegmentKind::Support, 0, -1);
          continue;
        }
      }
    }
    pieces.add(std::move(idx), SegmentKind::Object, 0, static_cast<int>(pieces.size()));
  }
  return supports;
}

/// Stage 4: the pool (small regions and off-plane rests of support groups), clustered regardless
/// of colour: the thesis' extension, so objects that colour shattered come back whole. With a
/// facet angle the pool is cut into smooth facets instead, which the convex refinement joins
/// across convex edges only: a textured box standing on another then stays apart from it.
void poolPieces(const Cloud& cloud, const NeighbourGraph& graph, DerivedCache& derived, float radius, const CbsConfig& c,
                std::vector<int>& pool, Pieces& p) {
  const int n = static_cast<int>(cloud.size());
  const bool facets = c.facet_angle > 0.f && c.convex_merge;
  const bool split_regions = facets && c.split_regions;
  if (pool.empty() && !split_regions) return;
  std::sort(pool.begin(), pool.end());
  // label: 0 pool, s + 1 object segment s (when split), -1 otherwise
  std::vector<int> label(n, -1);
  for (int i : pool) label[i] = 0;
  if (split_regions)
    for (std::size_t s = 0; s < p.size(); ++s)
      if (p.kind[s] == SegmentKind::Object)
        for (int i : p.segs[s]) label[i] = static_cast<int>(s) + 1;
  std::vector<std::vector<int>> pieces;
  if (facets) {
    std::vector<char> mask(n, 0);
    std::vector<int> members;  // the pool, or with split regions every object voxel too
    for (int i = 0; i < n; ++i)
      if ((mask[i] = label[i] >= 0)) members.push_back(i);
    // The normals depend only on the mask, the distance and the hops; over a sweep the mask
    // (every voxel off the supports) is mostly the same, so they are shared (DerivedCache).
    const std::string key = "cbs.normals " + DerivedCache::key(radius) + " " + DerivedCache::key(c.distance) + " " +
                            std::to_string(c.normal_hops) + " " + std::to_string(fnv1a(mask.data(), mask.size()));
    const auto normals_ptr = derived.get<std::vector<Eigen::Vector3f>>(
        key, [&] { return voxelNormals(cloud, graph, members, mask, c.distance, c.normal_hops); });
    const auto& normals = *normals_ptr;
    const float cos_facet = std::cos(c.facet_angle * kPiF / 180.f);
    pieces = clusterPieces(graph, pool, label, 0, c.pool_tolerance, &normals, cos_facet);
    if (split_regions) {
      const std::size_t grown = p.size();
      for (std::size_t s = 0; s < grown; ++s) {
        if (p.kind[s] != SegmentKind::Object) continue;
        auto parts = clusterPieces(graph, p.segs[s], label, static_cast<int>(s) + 1, c.pool_tolerance, &normals, cos_facet);
        p.segs[s] = std::move(parts[0]);
        p.pooled[s] = 1;
        for (std::size_t k = 1; k < parts.size(); ++k) p.add(std::move(parts[k]), SegmentKind::Object, 1, p.colour_of[s]);
      }
    }
  } else {
    pieces = clusterPieces(graph, pool, label, 0, c.pool_tolerance, nullptr, -2.f);
  }
  for (auto& piece : pieces) {
    if (!facets && static_cast<int>(piece.size()) < c.min_pooled) continue;
    p.add(std::move(piece), SegmentKind::Object, 1, -1);
  }
}

/// Stage 5: segments lying mostly on a support plane, inside its footprint (grown by a few
/// centimetres for pieces torn off its edge), are support too.
void markSupportFragments(const Cloud& cloud, const std::vector<SupportPlane>& supports, const CbsConfig& c, Pieces& p) {
  const float grow = kFootprintGrowth;
  for (std::size_t s = 0; s < p.size(); ++s) {
    if (p.kind[s] != SegmentKind::Object) continue;
    for (const SupportPlane& sp : supports) {
      int on = 0;
      for (int i : p.segs[s]) {
        const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - sp.shape.centroid;
        const float u = d.dot(sp.shape.axes[1]), v = d.dot(sp.shape.axes[2]);
        if (std::abs(d.dot(sp.shape.axes[0])) <= c.support_margin && u >= sp.lo1 - grow && u <= sp.hi1 + grow &&
            v >= sp.lo2 - grow && v <= sp.hi2 + grow)
          ++on;
      }
      if (on >= c.support_fraction * double(p.segs[s].size())) {
        p.kind[s] = SegmentKind::Support;
        break;
      }
    }
  }
}

/// Stage 6: object pieces meeting in a convex or flat edge are one object (faces of a box split
/// by shading or print, facets of a cylinder); a concave edge (a box standing on another, a pot
/// on a tin) separates. Convexity is judged on patches a few voxels deep on both sides of the
/// contact, as in LCCP: convex when (n_a - n_b) . (c_a - c_b) > 0.
class ConvexRefinement {
 public:
  ConvexRefinement(const Cloud& cloud, const NeighbourGraph& graph, const CbsConfig& c, Pieces& p)
      : cloud_(cloud), graph_(graph), c_(c), p_(p), n_(static_cast<int>(cloud.size())), m_(p.size()),
        rd2_(c.region_distance * c.region_distance), d2_(c.distance * c.distance),
        cos_flat_(std::cos(c.concavity_tolerance * kPiF / 180.f)), seg_of_(n_, -1), uf_(static_cast<int>(m_)),
        piece_size_(m_, 0), piece_colours_(m_), mark_(n_, -1) {}

  /// Joins the pieces and compacts the list; returns the number of joins.
  std::size_t run() {
    for (std::size_t s = 0; s < m_; ++s)
      if (p_.kind[s] == SegmentKind::Object)
        for (int i : p_.segs[s]) seg_of_[i] = static_cast<int>(s);
    for (std::size_t s = 0; s < m_; ++s) piece_size_[s] = static_cast<int>(p_.segs[s].size());
    absorbSmallPieces();
    joinConvexEdges();
    return compact();
  }

 private:
  struct Join {
    int a, b, contacts;
    bool convex;
  };

  /// (a << 32 | b, voxel of a touching b), sorted: each key's run is a's side of the a-b edge.
  void collectContacts() {
    contacts_.clear();
    for (int i = 0; i < n_; ++i) {
      const int a = seg_of_[i];
      if (a < 0) continue;
      for (const Neighbour* nb = graph_.begin(i); nb != graph_.end(i); ++nb) {
        const int b = seg_of_[nb->j];
        if (b < 0 || b == a || nb->d2 > rd2_) continue;
        contacts_.emplace_back(static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint64_t>(b), i);
      }
    }
    std::sort(contacts_.begin(), contacts_.end());
    contacts_.erase(std::unique(contacts_.begin(), contacts_.end()), contacts_.end());
  }
  std::size_t runEnd(std::size_t c) const {
    const std::uint64_t key = contacts_[c].first;
    while (c < contacts_.size() && contacts_[c].first == key) ++c;
    return c;
  }
  static int first(std::uint64_t key) { return static_cast<int>(key >> 32); }
  static int second(std::uint64_t key) { return static_cast<int>(key & 0xFFFFFFFFu); }

  /// Pass 1: pieces too small for a trustworthy normal join the larger neighbour they touch
  /// most. They join one side only, so a band of them cannot bridge a concave edge.
  void absorbSmallPieces() {
    const int min_facet = c_.min_facet_size;
    collectContacts();
    std::vector<int> best_neighbour(m_, -1), best_contacts(m_, 0);
    for (std::size_t c = 0; c < contacts_.size();) {
      const std::size_t e = runEnd(c);
      const int a = first(contacts_[c].first), b = second(contacts_[c].first);
      if (piece_size_[a] < min_facet && piece_size_[b] >= min_facet && static_cast<int>(e - c) > best_contacts[a]) {
        best_contacts[a] = static_cast<int>(e - c);
        best_neighbour[a] = b;
      }
      c = e;
    }
    for (std::size_t s = 0; s < m_; ++s)
      if (best_neighbour[s] >= 0) uf_.unite(static_cast<int>(s), best_neighbour[s]);
    for (int i = 0; i < n_; ++i)
      if (seg_of_[i] >= 0) seg_of_[i] = uf_.find(seg_of_[i]);
    std::fill(piece_size_.begin(), piece_size_.end(), 0);
    std::vector<int> largest(m_, -1);
    for (std::size_t s = 0; s < m_; ++s) {
      const int r = uf_.find(static_cast<int>(s));
      piece_size_[r] += static_cast<int>(p_.segs[s].size());
      if (largest[r] < 0 || p_.segs[s].size() > p_.segs[largest[r]].size()) largest[r] = static_cast<int>(s);
    }
    for (std::size_t s = 0; s < m_; ++s)
      if (largest[s] >= 0 && p_.colour_of[largest[s]] >= 0) piece_colours_[s] = {p_.colour_of[largest[s]]};
  }

  /// Shape of piece a's voxels within `edge_patch_hops` steps of its contacts [first, last).
  Shape patch(std::size_t first_contact, std::size_t last_contact, int a) {
    ++stamp_;
    queue_.clear();
    for (std::size_t c = first_contact; c < last_contact; ++c) {
      mark_[contacts_[c].second] = stamp_;
      queue_.push_back(contacts_[c].second);
    }
    std::size_t head = 0;
    for (int h = 0; h < c_.edge_patch_hops; ++h) {
      const std::size_t level_end = queue_.size();
      for (; head < level_end; ++head) {
        const int q = queue_[head];
        for (const Neighbour* nb = graph_.begin(q); nb != graph_.end(q); ++nb) {
          if (seg_of_[nb->j] != a || mark_[nb->j] == stamp_ || nb->d2 > d2_) continue;
          mark_[nb->j] = stamp_;
          queue_.push_back(nb->j);
        }
      }
    }
    return shapeOf(cloud_, queue_);
  }

  /// Pass 2: convexity between the pieces (decided on this pass's pieces, joined afterwards):
  /// convex edges first, then flat ones by contact length. With the colour guard, a join may not
  /// connect two different colour regions (not even through colourless pool pieces) across a
  /// flat edge: there colour is the only cue that two objects are two.
  void joinConvexEdges() {
    const int min_facet = c_.min_facet_size;
    collectContacts();
    std::vector<Join> joins;
    for (std::size_t c = 0; c < contacts_.size();) {
      const std::size_t e = runEnd(c);
      const int a = first(contacts_[c].first), b = second(contacts_[c].first);
      if (a < b && piece_size_[a] >= min_facet && piece_size_[b] >= min_facet && e - c >= kMinEdgeContacts) {
        const std::uint64_t rkey = static_cast<std::uint64_t>(b) << 32 | static_cast<std::uint64_t>(a);
        const std::size_t rb = static_cast<std::size_t>(
            std::lower_bound(contacts_.begin(), contacts_.end(), std::make_pair(rkey, INT_MIN)) - contacts_.begin());
        const std::size_t re = rb < contacts_.size() && contacts_[rb].first == rkey ? runEnd(rb) : rb;
        if (re - rb >= kMinEdgeContacts) {
          const Shape pa = patch(c, e, a);
          const Shape pb = patch(rb, re, b);
          const Eigen::Vector3f na = normalTowardsSensor(pa), nb = normalTowardsSensor(pb);
          // Flat: normals within the tolerance, whatever the sign (noise decides it there).
          const bool flat = na.dot(nb) >= cos_flat_;
          const bool convex = !flat && (na - nb).dot(pa.centroid - pb.centroid) > 0;
          if (convex || flat) joins.push_back({a, b, static_cast<int>(e - c + re - rb), convex});
        }
      }
      c = e;
    }
    std::stable_sort(joins.begin(), joins.end(), [](const Join& x, const Join& y) {
      return x.convex != y.convex ? x.convex : x.contacts > y.contacts;
    });
    for (const Join& j : joins) {
      const int ra = uf_.find(j.a), rb = uf_.find(j.b);
      if (ra == rb) continue;
      auto& ca = piece_colours_[ra];
      auto& cb = piece_colours_[rb];
      // Pieces of one colour region always belong together; otherwise, between two colour
      // regions even a convex edge must be a real shared edge, not a corner.
      const bool shared = std::find_first_of(ca.begin(), ca.end(), cb.begin(), cb.end()) != ca.end();
      if (c_.colour_guard && !ca.empty() && !cb.empty() && !shared && (!j.convex || j.contacts < kGuardEdgeContacts))
        continue;
      uf_.unite(ra, rb);
      std::vector<int> both = ca;
      both.insert(both.end(), cb.begin(), cb.end());
      std::sort(both.begin(), both.end());
      both.erase(std::unique(both.begin(), both.end()), both.end());
      ca.clear();
      cb.clear();
      piece_colours_[uf_.find(ra)] = std::move(both);
    }
  }

  /// Moves every joined object piece into the first piece of its group, keeping the order.
  std::size_t compact() {
    std::size_t joins = 0;
    std::vector<int> target(m_, -1);
    std::size_t k = 0;
    for (std::size_t s = 0; s < m_; ++s) {
      const int r = p_.kind[s] == SegmentKind::Object ? uf_.find(static_cast<int>(s)) : -1;
      if (r >= 0 && target[r] >= 0) {
        auto& dst = p_.segs[target[r]];
        dst.insert(dst.end(), p_.segs[s].begin(), p_.segs[s].end());
        p_.pooled[target[r]] &= p_.pooled[s];
        ++joins;
        continue;
      }
      if (r >= 0) target[r] = static_cast<int>(k);
      if (k != s) {
        p_.segs[k] = std::move(p_.segs[s]);
        p_.kind[k] = p_.kind[s];
        p_.pooled[k] = p_.pooled[s];
      }
      ++k;
    }
    p_.segs.resize(k);
    p_.kind.resize(k);
    p_.pooled.resize(k);
    return joins;
  }

  const Cloud& cloud_;
  const NeighbourGraph& graph_;
  const CbsConfig& c_;
  Pieces& p_;
  const int n_;
  const std::size_t m_;
  const float rd2_, d2_, cos_flat_;
  std::vector<int> seg_of_;
  std::vector<std::pair<std::uint64_t, int>> contacts_;
  UnionFind uf_;
  std::vector<int> piece_size_;
  /// Per root: the colour regions its pieces were cut from (empty: pool pieces only).
  std::vector<std::vector<int>> piece_colours_;
  std::vector<int> mark_, queue_;
  int stamp_ = 0;
};

/// Stage 7: pooled leftovers below the minimum are noise; huge non-support segments, and those
/// longer than any tabletop object (a table edge, a shelf board, a wall strip), are background.
VoxelSegments finalSegments(const Cloud& cloud, const CbsConfig& c, Pieces& p) {
  VoxelSegments out;
  for (std::size_t s = 0; s < p.size(); ++s) {
    const int sz = static_cast<int>(p.segs[s].size());
    if (p.pooled[s] && sz < c.min_pooled) continue;
    if (p.kind[s] == SegmentKind::Object) std::sort(p.segs[s].begin(), p.segs[s].end());
    SegmentKind k = p.kind[s];
    if (k == SegmentKind::Object && exceedsObjectLimits(cloud, p.segs[s], c.limits)) k = SegmentKind::Background;
    out.push_back({std::move(p.segs[s]), k});
  }
  return out;
}

ParameterBinding<CbsConfig> cbsBinding() {
  using C = CbsConfig;
  ParameterBinding<C> b;
  b.number(&C::distance, "distance", "Point distance", "m", 0.002, 0.1, 0.001, 0.012,
              "Region growing joins voxels at most this far apart on the 1 cm grid (other grids scale it with the "
           "voxel size; thesis: 1-5 cm). Keep it above 1 cm: 1.2 cm links face neighbours only.")
      .number(&C::point_color_threshold, "point_color_threshold", "Point colour threshold", "RGB", 0, 442, 0.5, 22,
              "Neighbouring voxels join a region when their RGB colours (0-255) differ by less than this (thesis: 10-30).")
      .number(&C::region_color_threshold, "region_color_threshold", "Region colour threshold", "RGB", 0, 442, 0.5, 6,
              "Touching regions merge when their mean colours differ by less than this (thesis: 4-7).")
      .number(&C::region_distance, "region_distance", "Region distance", "m", 0.002, 0.1, 0.001, 0.02,
              "Two regions touch when a voxel of one lies within this distance of a voxel of the other (on the 1 cm grid; "
              "other grids scale it with the voxel size).")
      .number(&C::min_segment, "min_segment_size", "Minimum segment size", "voxels", 1, 100000, 1, 40,
              "Regions smaller than this after merging are pooled and re-clustered regardless of colour.")
      .number(&C::pool_tolerance, "small_cluster_tolerance", "Small-region cluster tolerance", "m", 0.002, 0.1, 0.001, 0.02,
              "Euclidean cluster tolerance for the pool of small regions (on the 1 cm grid; other grids scale it with the voxel size).")
      .number(&C::min_pooled, "min_pooled_size", "Minimum pooled cluster size", "voxels", 1, 100000, 1, 40,
              "Segments made of pooled voxels only with fewer voxels are dropped as noise.")
      .number(&C::facet_angle, "facet_angle", "Pool facet angle", "deg", 0, 90, 1, 13,
              "The pool is split into smooth facets (neighbour normals within this angle) that the convex "
           "refinement joins again; 0 = plain Euclidean clustering of the pool.")
      .flag(&C::split_regions, "split_regions", "Split regions into facets", true,
            "Also cut grown colour regions into smooth facets, so a region that leaked across a concave "
           "crease is cut there.")
      .number(&C::normal_hops, "normal_hops", "Normal neighbourhood", "steps", 1, 10, 1, 2,
              "Voxel normals (for facets) are fitted to the voxels reachable in this many point-distance steps.")
      .number(&C::min_facet_size, "min_facet_size", "Minimum facet size", "voxels", 1, 1000, 1, 8,
              "Smaller pieces have no reliable normal; they join the neighbour they touch most.")
      .flag(&C::convex_merge, "convex_merge", "Convex refinement", true,
            "Join object segments that meet in a convex or flat edge; concave edges separate objects.")
      .number(&C::concavity_tolerance, "concavity_tolerance", "Concavity tolerance", "deg", 0, 90, 1, 20,
              "Edges whose two sides' normals differ by less than this count as flat and join.")
      .flag(&C::colour_guard, "colour_guard", "Colour guard", false,
            "Flat edges never join two different colour regions, not even through pool pieces; only "
           "convex edges do. Keeps flush objects of different colour apart, but splits printed faces.")
      .number(&C::edge_patch_hops, "edge_patch_hops", "Edge patch depth", "steps", 1, 20, 1, 3,
              "Depth of the surface patches on both sides of an edge whose normals decide convexity.")
      .number(&C::support_min_size, "support_min_size", "Support minimum size", "voxels", 10, 10000000, 10, 1000,
              "Segments with at least this many voxels on one plane can be support.")
      .number(&C::support_inlier_ratio, "support_inlier_ratio", "Support inlier ratio", "", 0, 1, 0.05, 0.6,
              "A large segment is support when at least this fraction of it lies on one plane (RANSAC).")
      .number(&C::support_min_extent, "support_min_extent", "Support minimum extent", "m", 0, 2, 0.005, 0.08,
              "Smallest in-plane spread (standard deviation along the second principal axis) of support.")
      .number(&C::support_margin, "support_margin", "Support margin", "m", 0.001, 0.1, 0.001, 0.015,
              "RANSAC inlier distance of support planes; voxels this close to one lie on it.")
      .number(&C::support_fraction, "support_fraction", "Support fragment fraction", "", 0, 1, 0.05, 0.7,
              "Segments with at least this fraction of voxels on a support plane are support fragments.");
  bindObjectLimits(b, &C::limits);
  bindPanelRule(b, &C::panels)
      .number(&C::seed, "seed", "Random seed", "", 0, 1000000, 1, 1,
              "Seed of the RANSAC plane sampler.");
  return b;
}

}  // namespace

CbsSegmenter::CbsSegmenter() : AlgorithmSegmenter(cbsBinding()) {}

VoxelSegments CbsSegmenter::segmentVoxels(VoxelFrame& frame, const CbsConfig& config) const {
  const Cloud& cloud = frame.cloud();
  if (cloud.empty()) return {};

  // The neighbourhood distances are set for the 1 cm grid; on another grid they scale with the
  // voxels, so that every neighbourhood keeps its voxel count and no stage grows faster than the
  // voxels (at 5 mm the metric ones held four times the neighbours of 1 cm: cbs went as n^2).
  CbsConfig c = config;
  const float leaf = frame.preprocess.leaf;
  if (leaf > 0.f && leaf != kReferenceLeaf) {
    const float scale = leaf / kReferenceLeaf;
    c.distance *= scale;
    c.region_distance *= scale;
    c.pool_tolerance *= scale;
    std::ostringstream note;
    note << "distances scaled by " << scale << " for the " << leaf * 1000.f << " mm voxel grid";
    frame.diagnostics.notes.push_back(note.str());
  }

  // 0. One neighbour graph for every stage, shared between the parameter sets of a sweep that
  // agree on the radius (see DerivedCache).
  const float radius = std::max({c.distance, c.region_distance, c.pool_tolerance});
  const auto graph_ptr = frame.pre.derived->get<NeighbourGraph>("cbs.graph " + DerivedCache::key(radius),
                                                                [&] { return NeighbourGraph(cloud, radius); });
  const NeighbourGraph& graph = *graph_ptr;
  frame.stage("neighbours", 0.2);

  std::vector<int> region;
  const int regions = growRegions(cloud, graph, c.distance, c.point_color_threshold, region);
  frame.stage("growing", 0.3);

  UnionFind uf = mergeRegions(cloud, graph, region, regions, c.region_distance, c.region_color_threshold);
  frame.stage("merging", 0.4);

  std::vector<int> pool;
  std::vector<std::vector<int>> groups = mergedGroups(region, uf, regions, c.min_segment, pool);
  Pieces pieces;
  const std::vector<SupportPlane> supports =
      findSupports(cloud, groups, frame.scan.up.normalized(), c, pool, pieces, frame.diagnostics);
  frame.stage("support", 0.5);

  const std::size_t grown_segments = pieces.size();
  const std::size_t pool_size = pool.size();
  poolPieces(cloud, graph, *frame.pre.derived, radius, c, pool, pieces);
  frame.stage("pooling", 0.6);

  markSupportFragments(cloud, supports, c, pieces);
  frame.stage("fragments", 0.65);

  const std::size_t joins = c.convex_merge ? ConvexRefinement(cloud, graph, c, pieces).run() : 0;
  frame.stage("convex", 0.9);

  VoxelSegments out = finalSegments(cloud, c, pieces);
  applyPanelRule(cloud, c.panels, out, frame.diagnostics, frame.preprocess.leaf);
  frame.diagnostics.notes.push_back(
      std::to_string(regions) + " regions grown, " + std::to_string(grown_segments) + " segments after merging, " +
      std::to_string(pool_size) + " voxels pooled, " + std::to_string(supports.size()) + " support planes, " +
      std::to_string(joins) + " convex joins");
  return out;
}

std::unique_ptr<Segmenter> makeCbsSegmenter() { return std::make_unique<CbsSegmenter>(); }

}  // namespace rasor
