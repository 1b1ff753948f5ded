#include "core/segmentation/cbs.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <numeric>

#include "core/common/hash.h"
#include "core/common/timer.h"
#include "core/geometry/clustering.h"
#include "core/geometry/plane.h"
#include "core/preprocess/preprocess.h"
#include "core/segmentation/factories.h"

namespace rasor {
namespace {

constexpr float kPi = 3.14159265358979f;

inline float dist2(const PointT& a, const PointT& b) {
  const float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

/// Squared RGB distance on the 0-255 scale.
inline int colour2(const PointT& a, const PointT& b) {
  const int dr = int(a.r) - int(b.r), dg = int(a.g) - int(b.g), db = int(a.b) - int(b.b);
  return dr * dr + dg * dg + db * db;
}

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
  Eigen::Vector3d mean(0, 0, 0);
  for (int i : idx) mean += cloud.points[i].getVector3fMap().cast<double>();
  mean /= double(std::max<std::size_t>(1, idx.size()));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = cloud.points[i].getVector3fMap().cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= double(std::max<std::size_t>(1, idx.size()));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  s.centroid = mean.cast<float>();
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

}  // namespace

CbsSegmenter::CbsSegmenter() {
  schema_ = ParameterSchema(preprocessSpecs());
  schema_.append({
      numberSpec("distance", "Point distance", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.012,
           "Region growing joins voxels at most this far apart (thesis: 1-5 cm); keep it above the voxel size "
           "(1.2 cm on 1 cm voxels links face neighbours only)."),
      numberSpec("point_color_threshold", "Point colour threshold", "RGB", ParamType::Double, 0, 442, 0.5, 22,
           "Neighbouring voxels join a region when their RGB colours (0-255) differ by less than this (thesis: 10-30)."),
      numberSpec("region_color_threshold", "Region colour threshold", "RGB", ParamType::Double, 0, 442, 0.5, 6,
           "Touching regions merge when their mean colours differ by less than this (thesis: 4-7)."),
      numberSpec("region_distance", "Region distance", "m", ParamType::Double, 0.002, 0.1, 0.001, 0.02,
           "Two regions touch when a voxel of one lies within this distance of a voxel of the other."),
      numberSpec("min_segment_size", "Minimum segment size", "voxels", ParamType::Int, 1, 100000, 1, 40,
           "Regions smaller than this after merging are pooled and re-clustered regardless of colour."),
      numberSpec("small_cluster_tolerance", "Small-region cluster tolerance", "m", ParamType::Double, 0.002, 0.1, 0.001,
           0.02, "Euclidean cluster tolerance for the pool of small regions."),
      numberSpec("min_pooled_size", "Minimum pooled cluster size", "voxels", ParamType::Int, 1, 100000, 1, 40,
           "Segments made of pooled voxels only with fewer voxels are dropped as noise."),
      numberSpec("facet_angle", "Pool facet angle", "deg", ParamType::Double, 0, 90, 1, 13,
           "The pool is split into smooth facets (neighbour normals within this angle) that the convex "
           "refinement joins again; 0 = plain Euclidean clustering of the pool."),
      numberSpec("split_regions", "Split regions into facets", "", ParamType::Bool, 0, 1, 1, 1,
           "Also cut grown colour regions into smooth facets, so a region that leaked across a concave "
           "crease is cut there."),
      numberSpec("normal_hops", "Normal neighbourhood", "steps", ParamType::Int, 1, 10, 1, 2,
           "Voxel normals (for facets) are fitted to the voxels reachable in this many point-distance steps."),
      numberSpec("min_facet_size", "Minimum facet size", "voxels", ParamType::Int, 1, 1000, 1, 8,
           "Smaller pieces have no reliable normal; they join the neighbour they touch most."),
      numberSpec("convex_merge", "Convex refinement", "", ParamType::Bool, 0, 1, 1, 1,
           "Join object segments that meet in a convex or flat edge; concave edges separate objects."),
      numberSpec("concavity_tolerance", "Concavity tolerance", "deg", ParamType::Double, 0, 90, 1, 20,
           "Edges whose two sides' normals differ by less than this count as flat and join."),
      numberSpec("colour_guard", "Colour guard", "", ParamType::Bool, 0, 1, 1, 0,
           "Flat edges never join two different colour regions, not even through pool pieces; only "
           "convex edges do. Keeps flush objects of different colour apart, but splits printed faces."),
      numberSpec("edge_patch_hops", "Edge patch depth", "steps", ParamType::Int, 1, 20, 1, 3,
           "Depth of the surface patches on both sides of an edge whose normals decide convexity."),
      numberSpec("support_min_size", "Support minimum size", "voxels", ParamType::Int, 10, 10000000, 10, 1000,
           "Segments with at least this many voxels on one plane can be support."),
      numberSpec("support_inlier_ratio", "Support inlier ratio", "", ParamType::Double, 0, 1, 0.05, 0.6,
           "A large segment is support when at least this fraction of it lies on one plane (RANSAC)."),
      numberSpec("support_min_extent", "Support minimum extent", "m", ParamType::Double, 0, 2, 0.005, 0.08,
           "Smallest in-plane spread (standard deviation along the second principal axis) of support."),
      numberSpec("support_margin", "Support margin", "m", ParamType::Double, 0.001, 0.1, 0.001, 0.015,
           "RANSAC inlier distance of support planes; voxels this close to one lie on it."),
      numberSpec("support_fraction", "Support fragment fraction", "", ParamType::Double, 0, 1, 0.05, 0.7,
           "Segments with at least this fraction of voxels on a support plane are support fragments."),
      numberSpec("max_object_size", "Maximum object size", "voxels", ParamType::Int, 10, 10000000, 100, 20000,
           "Larger segments that are not support are background, not object candidates."),
      numberSpec("max_object_length", "Maximum object length", "m", ParamType::Double, 0.05, 10, 0.05, 0.6,
           "Segments longer than this (along their main axis) are background: table edges, boards, walls."),
      numberSpec("seed", "Random seed", "", ParamType::Int, 0, 1000000, 1, 1, "Seed of the RANSAC plane sampler."),
  });
}

Segmentation CbsSegmenter::segment(const Scan& scan, const ParameterSet& params, ProgressSink* progress) const {
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  Stopwatch sw;
  const Preprocessed pre = preprocess(*scan.cloud, preprocessParams(params));
  result.addTiming("preprocess", sw.lap());
  checkCancel(progress);
  const Cloud& cloud = *pre.cloud;
  const int n = static_cast<int>(cloud.size());
  if (n == 0) {
    result.finalizeLabels(scan.cloud->size());
    return result;
  }

  const float distance = static_cast<float>(params.number("distance"));
  const float region_distance = static_cast<float>(params.number("region_distance"));
  const float pool_tolerance = static_cast<float>(params.number("small_cluster_tolerance"));
  const int min_segment = params.integer("min_segment_size");
  const int min_pooled = params.integer("min_pooled_size");
  const int max_object = params.integer("max_object_size");
  const float max_length = static_cast<float>(params.number("max_object_length"));

  // Shared between the parameter sets of a sweep that agree on the radius (see DerivedCache).
  const float radius = std::max({distance, region_distance, pool_tolerance});
  const auto graph_ptr = pre.derived->get<NeighbourGraph>("cbs.graph " + DerivedCache::key(radius),
                                                          [&] { return NeighbourGraph(cloud, radius); });
  const NeighbourGraph& graph = *graph_ptr;
  result.addTiming("neighbours", sw.lap());
  checkCancel(progress);

  std::vector<int> region;
  const int regions = growRegions(cloud, graph, distance, params.number("point_color_threshold"), region);
  result.addTiming("growing", sw.lap());
  checkCancel(progress);

  UnionFind uf = mergeRegions(cloud, graph, region, regions, region_distance, params.number("region_color_threshold"));
  result.addTiming("merging", sw.lap());
  checkCancel(progress);

  // Groups of merged regions; those below the minimum size go to the pool.
  std::vector<int> group_index(regions, -1), group_total(regions, 0);
  for (int i = 0; i < n; ++i) ++group_total[uf.find(region[i])];
  std::vector<std::vector<int>> groups;
  std::vector<int> pool;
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

  // 3. Support: a large group that mostly lies on one wide plane is support (its plane inliers);
  // the rest of it (an object whose colour matched the table's) goes to the pool.
  const int support_min_size = params.integer("support_min_size");
  const float support_min_extent = static_cast<float>(params.number("support_min_extent"));
  const double support_inliers = params.number("support_inlier_ratio");
  const float margin = static_cast<float>(params.number("support_margin"));
  std::vector<std::vector<int>> segs;  // voxel indices per segment
  std::vector<std::string> kind;       // "object", "support", "background"
  std::vector<char> pooled;            // made of pool voxels only
  std::vector<int> colour_of;          // colour region (group) a segment was cut from; -1 pool
  std::vector<SupportPlane> supports;
  const Eigen::Vector3f up = scan.up.normalized();
  std::vector<char> flag(n, 0);
  for (auto& idx : groups) {
    if (static_cast<int>(idx.size()) >= support_min_size) {
      RansacOptions o;
      o.distance = margin;
      o.iterations = 50;  // the table is most of its group: P(no all-inlier sample) < 1e-4
      o.seed = static_cast<std::uint32_t>(params.integer("seed"));
      PlaneFit fit = ransacPlane(cloud, idx, o);
      const int inl = static_cast<int>(fit.inliers.size());
      if (inl >= support_min_size && inl >= support_inliers * double(idx.size())) {
        SupportPlane sp;
        sp.shape = shapeOf(cloud, fit.inliers);
        if (sp.shape.spread[1] >= support_min_extent) {
          for (int i : fit.inliers) {
            const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - sp.shape.centroid;
            const float u = d.dot(sp.shape.axes[1]), v = d.dot(sp.shape.axes[2]);
            sp.lo1 = std::min(sp.lo1, u); sp.hi1 = std::max(sp.hi1, u);
            sp.lo2 = std::min(sp.lo2, v); sp.hi2 = std::max(sp.hi2, v);
          }
          PlaneDiagnostic d;
          Eigen::Vector3f normal = sp.shape.axes[0];
          const bool horizontal = std::abs(normal.dot(up)) > 0.5f;
          if (horizontal ? normal.dot(up) < 0 : normal.dot(sp.shape.centroid) > 0) normal = -normal;
          d.coefficients << normal, -normal.dot(sp.shape.centroid);
          d.inliers = inl;
          d.height = up.dot(sp.shape.centroid);
          result.diagnostics.planes.push_back(d);
          supports.push_back(sp);
          for (int i : fit.inliers) flag[i] = 1;
          for (int i : idx)
            if (!flag[i]) pool.push_back(i);
          for (int i : fit.inliers) flag[i] = 0;
          segs.push_back(std::move(fit.inliers));
          kind.push_back("support");
          pooled.push_back(0);
          colour_of.push_back(-1);
          continue;
        }
      }
    }
    segs.push_back(std::move(idx));
    kind.push_back("object");
    pooled.push_back(0);
    colour_of.push_back(static_cast<int>(segs.size()) - 1);
  }
  result.addTiming("support", sw.lap());
  checkCancel(progress);

  // 4. The pool (small regions and off-plane rests of support groups), clustered regardless of
  // colour: the thesis' extension, so objects that colour shattered come back whole. With a facet
  // angle the pool is cut into smooth facets instead, which the convex refinement joins across
  // convex edges only: a textured box standing on another then stays apart from it.
  const std::size_t grown_segments = segs.size();
  const std::size_t pool_size = pool.size();
  const float facet_angle = static_cast<float>(params.number("facet_angle"));
  const bool facets = facet_angle > 0.f && params.flag("convex_merge");
  const bool split_regions = facets && params.flag("split_regions");
  if (!pool.empty() || split_regions) {
    std::sort(pool.begin(), pool.end());
    // label: 0 pool, s + 1 object segment s (when split), -1 otherwise
    std::vector<int> label(n, -1);
    for (int i : pool) label[i] = 0;
    if (split_regions)
      for (std::size_t s = 0; s < segs.size(); ++s)
        if (kind[s] == "object")
          for (int i : segs[s]) label[i] = static_cast<int>(s) + 1;
    std::vector<std::vector<int>> pieces;
    if (facets) {
      std::vector<char> mask(n, 0);
      std::vector<int> members;  // the pool, or with split regions every object voxel too
      for (int i = 0; i < n; ++i)
        if ((mask[i] = label[i] >= 0)) members.push_back(i);
      // The normals depend only on the mask, the distance and the hops; over a sweep the mask
      // (every voxel off the supports) is mostly the same, so they are shared (DerivedCache).
      const int hops = params.integer("normal_hops");
      const std::string key = "cbs.normals " + DerivedCache::key(radius) + " " + DerivedCache::key(distance) + " " + std::to_string(hops) + " " +
                              std::to_string(fnv1a(mask.data(), mask.size()));
      const auto normals_ptr = pre.derived->get<std::vector<Eigen::Vector3f>>(
          key, [&] { return voxelNormals(cloud, graph, members, mask, distance, hops); });
      const auto& normals = *normals_ptr;
      const float cos_facet = std::cos(facet_angle * kPi / 180.f);
      pieces = clusterPieces(graph, pool, label, 0, pool_tolerance, &normals, cos_facet);
      if (split_regions) {
        const std::size_t grown = segs.size();
        for (std::size_t s = 0; s < grown; ++s) {
          if (kind[s] != "object") continue;
          auto parts = clusterPieces(graph, segs[s], label, static_cast<int>(s) + 1, pool_tolerance, &normals, cos_facet);
          segs[s] = std::move(parts[0]);
          pooled[s] = 1;
          for (std::size_t k = 1; k < parts.size(); ++k) {
            segs.push_back(std::move(parts[k]));
            kind.push_back("object");
            pooled.push_back(1);
            colour_of.push_back(colour_of[s]);
          }
        }
      }
    } else {
      pieces = clusterPieces(graph, pool, label, 0, pool_tolerance, nullptr, -2.f);
    }
    for (auto& c : pieces) {
      if (!facets && static_cast<int>(c.size()) < min_pooled) continue;
      segs.push_back(std::move(c));
      kind.push_back("object");
      pooled.push_back(1);
      colour_of.push_back(-1);
    }
  }
  result.addTiming("pooling", sw.lap());
  checkCancel(progress);

  // 5. Support fragments: segments lying mostly on a support plane, inside its footprint (grown by
  // a few centimetres for pieces torn off its edge).
  const double fraction = params.number("support_fraction");
  const float grow = 0.05f;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    if (kind[s] != "object") continue;
    for (const SupportPlane& sp : supports) {
      int on = 0;
      for (int i : segs[s]) {
        const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - sp.shape.centroid;
        const float u = d.dot(sp.shape.axes[1]), v = d.dot(sp.shape.axes[2]);
        if (std::abs(d.dot(sp.shape.axes[0])) <= margin && u >= sp.lo1 - grow && u <= sp.hi1 + grow &&
            v >= sp.lo2 - grow && v <= sp.hi2 + grow)
          ++on;
      }
      if (on >= fraction * double(segs[s].size())) {
        kind[s] = "support";
        break;
      }
    }
  }
  result.addTiming("fragments", sw.lap());

  // 6. Convex refinement: object segments meeting in a convex or flat edge are one object (faces of
  // a box split by shading or print, facets of a cylinder); a concave edge (a box standing on
  // another, a pot on a tin) separates. Convexity is judged on patches a few voxels deep on both
  // sides of the contact, as in LCCP: convex when (n_a - n_b) . (c_a - c_b) > 0.
  std::size_t joins = 0;
  if (params.flag("convex_merge")) {
    const std::size_t m = segs.size();
    const float rd2 = region_distance * region_distance;
    const float d2 = distance * distance;
    const float cos_flat = std::cos(static_cast<float>(params.number("concavity_tolerance")) * kPi / 180.f);
    const int hops = params.integer("edge_patch_hops");
    const int min_facet = params.integer("min_facet_size");
    std::vector<int> seg_of(n, -1);
    for (std::size_t s = 0; s < m; ++s)
      if (kind[s] == "object")
        for (int i : segs[s]) seg_of[i] = static_cast<int>(s);
    // (a << 32 | b, voxel of a touching b), sorted: each key's run is a's side of the a-b edge.
    std::vector<std::pair<std::uint64_t, int>> contacts;
    auto collect_contacts = [&]() {
      contacts.clear();
      for (int i = 0; i < n; ++i) {
        const int a = seg_of[i];
        if (a < 0) continue;
        for (const Neighbour* nb = graph.begin(i); nb != graph.end(i); ++nb) {
          const int b = seg_of[nb->j];
          if (b < 0 || b == a || nb->d2 > rd2) continue;
          contacts.emplace_back(static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint64_t>(b), i);
        }
      }
      std::sort(contacts.begin(), contacts.end());
      contacts.erase(std::unique(contacts.begin(), contacts.end()), contacts.end());
    };
    auto run_end = [&](std::size_t c) {
      const std::uint64_t key = contacts[c].first;
      while (c < contacts.size() && contacts[c].first == key) ++c;
      return c;
    };
    UnionFind seg_uf(static_cast<int>(m));
    std::vector<int> piece_size(m, 0);
    // Per root: the colour regions its pieces were cut from (empty: pool pieces only).
    std::vector<std::vector<int>> piece_colours(m);
    for (std::size_t s = 0; s < m; ++s) piece_size[s] = static_cast<int>(segs[s].size());

    // Pass 1: pieces too small for a trustworthy normal join the larger neighbour they touch most.
    // They join one side only, so a band of them cannot bridge a concave edge.
    collect_contacts();
    {
      std::vector<int> best_neighbour(m, -1), best_contacts(m, 0);
      for (std::size_t c = 0; c < contacts.size();) {
        const std::size_t e = run_end(c);
        const int a = static_cast<int>(contacts[c].first >> 32), b = static_cast<int>(contacts[c].first & 0xFFFFFFFFu);
        if (piece_size[a] < min_facet && piece_size[b] >= min_facet && static_cast<int>(e - c) > best_contacts[a]) {
          best_contacts[a] = static_cast<int>(e - c);
          best_neighbour[a] = b;
        }
        c = e;
      }
      for (std::size_t s = 0; s < m; ++s)
        if (best_neighbour[s] >= 0) seg_uf.unite(static_cast<int>(s), best_neighbour[s]);
      for (int i = 0; i < n; ++i)
        if (seg_of[i] >= 0) seg_of[i] = seg_uf.find(seg_of[i]);
      std::fill(piece_size.begin(), piece_size.end(), 0);
      std::vector<int> largest(m, -1);
      for (std::size_t s = 0; s < m; ++s) {
        const int r = seg_uf.find(static_cast<int>(s));
        piece_size[r] += static_cast<int>(segs[s].size());
        if (largest[r] < 0 || segs[s].size() > segs[largest[r]].size()) largest[r] = static_cast<int>(s);
      }
      for (std::size_t s = 0; s < m; ++s)
        if (largest[s] >= 0 && colour_of[largest[s]] >= 0) piece_colours[s] = {colour_of[largest[s]]};
    }

    // Pass 2: convexity between the pieces (decided on this pass's pieces, joined afterwards).
    collect_contacts();
    std::vector<int> mark(n, -1), queue;
    int stamp = 0;
    auto patch = [&](std::size_t first, std::size_t last, int a) {
      ++stamp;
      queue.clear();
      for (std::size_t c = first; c < last; ++c) {
        mark[contacts[c].second] = stamp;
        queue.push_back(contacts[c].second);
      }
      std::size_t head = 0;
      for (int h = 0; h < hops; ++h) {
        const std::size_t level_end = queue.size();
        for (; head < level_end; ++head) {
          const int q = queue[head];
          for (const Neighbour* nb = graph.begin(q); nb != graph.end(q); ++nb) {
            if (seg_of[nb->j] != a || mark[nb->j] == stamp || nb->d2 > d2) continue;
            mark[nb->j] = stamp;
            queue.push_back(nb->j);
          }
        }
      }
      return shapeOf(cloud, queue);
    };
    struct Join {
      int a, b, contacts;
      bool convex;
    };
    std::vector<Join> joins_found;
    for (std::size_t c = 0; c < contacts.size();) {
      const std::size_t e = run_end(c);
      const int a = static_cast<int>(contacts[c].first >> 32), b = static_cast<int>(contacts[c].first & 0xFFFFFFFFu);
      if (a < b && piece_size[a] >= min_facet && piece_size[b] >= min_facet && e - c >= 3) {
        const std::uint64_t rkey = static_cast<std::uint64_t>(b) << 32 | static_cast<std::uint64_t>(a);
        const std::size_t rb = static_cast<std::size_t>(
            std::lower_bound(contacts.begin(), contacts.end(), std::make_pair(rkey, INT_MIN)) - contacts.begin());
        const std::size_t re = rb < contacts.size() && contacts[rb].first == rkey ? run_end(rb) : rb;
        if (re - rb >= 3) {
          const Shape pa = patch(c, e, a);
          const Shape pb = patch(rb, re, b);
          const Eigen::Vector3f na = normalTowardsSensor(pa), nb = normalTowardsSensor(pb);
          // Flat: normals within the tolerance, whatever the sign (noise decides it there).
          const bool flat = na.dot(nb) >= cos_flat;
          const bool convex = !flat && (na - nb).dot(pa.centroid - pb.centroid) > 0;
          if (convex || flat) {
            joins_found.push_back({a, b, static_cast<int>(e - c + re - rb), convex});
          }
        }
      }
      c = e;
    }
    // Convex edges first, then flat ones by contact length. With the colour guard, a join may not
    // connect two different colour regions (not even through colourless pool pieces) across a
    // flat edge: there colour is the only cue that two objects are two.
    const bool guard = params.flag("colour_guard");
    std::stable_sort(joins_found.begin(), joins_found.end(), [](const Join& x, const Join& y) {
      return x.convex != y.convex ? x.convex : x.contacts > y.contacts;
    });
    for (const Join& j : joins_found) {
      const int ra = seg_uf.find(j.a), rb = seg_uf.find(j.b);
      if (ra == rb) continue;
      auto& ca = piece_colours[ra];
      auto& cb = piece_colours[rb];
      // Pieces of one colour region always belong together; otherwise, between two colour
      // regions even a convex edge must be a real shared edge, not a corner where two boxes'
      // faces meet (16 contact voxels on both sides: about 8 cm of edge).
      const bool shared = std::find_first_of(ca.begin(), ca.end(), cb.begin(), cb.end()) != ca.end();
      if (guard && !ca.empty() && !cb.empty() && !shared && (!j.convex || j.contacts < 16)) continue;
      seg_uf.unite(ra, rb);
      std::vector<int> both = ca;
      both.insert(both.end(), cb.begin(), cb.end());
      std::sort(both.begin(), both.end());
      both.erase(std::unique(both.begin(), both.end()), both.end());
      ca.clear();
      cb.clear();
      piece_colours[seg_uf.find(ra)] = std::move(both);
    }
    std::vector<int> target(m, -1);
    std::size_t k = 0;
    for (std::size_t s = 0; s < m; ++s) {
      const int r = kind[s] == "object" ? seg_uf.find(static_cast<int>(s)) : -1;
      if (r >= 0 && target[r] >= 0) {
        auto& dst = segs[target[r]];
        dst.insert(dst.end(), segs[s].begin(), segs[s].end());
        pooled[target[r]] &= pooled[s];
        ++joins;
        continue;
      }
      if (r >= 0) target[r] = static_cast<int>(k);
      if (k != s) {
        segs[k] = std::move(segs[s]);
        kind[k] = kind[s];
        pooled[k] = pooled[s];
      }
      ++k;
    }
    segs.resize(k);
    kind.resize(k);
    pooled.resize(k);
  }
  result.addTiming("convex", sw.lap());

  // Final sizes: pooled leftovers below the minimum are noise; huge non-support segments are
  // background.
  std::vector<std::vector<int>> voxel_segments;
  std::vector<std::string> final_kind;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const int sz = static_cast<int>(segs[s].size());
    if (pooled[s] && sz < min_pooled) continue;
    if (kind[s] == "object") std::sort(segs[s].begin(), segs[s].end());
    std::string k = kind[s];
    // Longer than any tabletop object (the length of a uniform bar is sqrt(12) standard
    // deviations): a table edge, a shelf board, a wall strip.
    if (k == "object" && (sz > max_object || std::sqrt(12.f) * shapeOf(cloud, segs[s]).spread[2] > max_length))
      k = "background";
    final_kind.push_back(k);
    voxel_segments.push_back(std::move(segs[s]));
  }
  result.diagnostics.notes.push_back(
      std::to_string(regions) + " regions grown, " + std::to_string(grown_segments) + " segments after merging, " +
      std::to_string(pool_size) + " voxels pooled, " + std::to_string(supports.size()) + " support planes, " +
      std::to_string(joins) + " convex joins");

  auto expanded = pre.expand(voxel_segments);
  for (std::size_t s = 0; s < voxel_segments.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.object = final_kind[s] == "object";
    seg.kind = final_kind[s];
    result.segments.push_back(std::move(seg));
  }
  result.finalizeLabels(scan.cloud->size());
  result.addTiming("labels", sw.lap());
  return result;
}

std::unique_ptr<Segmenter> makeCbsSegmenter() { return std::make_unique<CbsSegmenter>(); }

}  // namespace rasor
