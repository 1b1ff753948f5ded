#include "core/grouping/patches.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

#include "core/common/math.h"
#include "core/common/timer.h"
#include "core/geometry/cell_index.h"
#include "core/geometry/circle_fit.h"
#include "core/geometry/moments.h"
#include "core/geometry/plane.h"

namespace rasor::grouping {
namespace {

/// Voxel neighbours within a radius, CSR layout, rows in voxel order (deterministic).
struct Neighbours {
  std::vector<int> offset, nbr;
  const int* begin(int i) const { return nbr.data() + offset[i]; }
  const int* end(int i) const { return nbr.data() + offset[i + 1]; }
};

Neighbours neighbours(const Cloud& cloud, float radius) {
  const int n = static_cast<int>(cloud.size());
  Neighbours g;
  g.offset.assign(n + 1, 0);
  if (n == 0) return g;
  const CellIndex grid(cloud, {}, radius);
  const float r2 = radius * radius;
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<std::size_t>(n) * 12);
  grid.sweep(static_cast<int>(std::ceil(radius / grid.cell())), [&](int i, auto&& visit) {
    const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
    visit([&](int j) {
      if (j != i && (cloud.points[j].getVector3fMap() - p).squaredNorm() <= r2) edges.emplace_back(i, j);
    });
  });
  // Counting sort by voxel, rows sorted: the same graph whatever order the sweep visits.
  for (const auto& e : edges) ++g.offset[e.first + 1];
  std::partial_sum(g.offset.begin(), g.offset.end(), g.offset.begin());
  g.nbr.resize(edges.size());
  std::vector<int> fill(g.offset.begin(), g.offset.end() - 1);
  for (const auto& e : edges) g.nbr[fill[e.first]++] = e.second;
#pragma omp parallel for schedule(dynamic, 1024)
  for (int i = 0; i < n; ++i) std::sort(g.nbr.begin() + g.offset[i], g.nbr.begin() + g.offset[i + 1]);
  return g;
}

/// Voxel normals (towards the sensor) from the voxel and its graph neighbours; NaN with fewer
/// than four points. The neighbour graph is needed anyway, so this costs one 3x3 solve per voxel.
std::vector<Eigen::Vector3f> graphNormals(const Cloud& cloud, const Neighbours& nb) {
  const int n = static_cast<int>(cloud.size());
  std::vector<Eigen::Vector3f> out(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  // Each voxel's normal depends on its own neighbourhood only: the same result on any team size.
#pragma omp parallel for schedule(dynamic, 512)
  for (int i = 0; i < n; ++i) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    const int k = static_cast<int>(nb.end(i) - nb.begin(i)) + 1;
    if (k < 4) continue;
    const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    Eigen::Matrix3f sq = Eigen::Matrix3f::Zero();
    for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
      const Eigen::Vector3f d = cloud.points[*j].getVector3fMap() - p;
      sum += d;
      sq.noalias() += d * d.transpose();
    }
    const Eigen::Vector3f mean = sum / float(k);
    const Eigen::Matrix3f cov = sq / float(k) - mean * mean.transpose();
    es.computeDirect(cov);
    Eigen::Vector3f nv = es.eigenvectors().col(0);
    if (nv.dot(p) > 0) nv = -nv;
    out[i] = nv;
  }
  return out;
}

float bhattacharyya(const std::vector<float>& a, const std::vector<float>& b) {
  float s = 0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) s += std::sqrt(a[k] * b[k]);
  return s;
}

/// Supports: up to max_supports RANSAC planes whose connected, normal-aligned inliers number at
/// least support_min_size voxels (the table, shelf boards, the floor, walls).
void findSupports(PatchGraph& g, const Neighbours& nb, const PatchParams& p) {
  const Cloud& cloud = *g.pre.cloud;
  const int n = static_cast<int>(cloud.size());
  std::vector<char> taken(n, 0);
  const float cos_s = std::cos(p.support_angle * kDegToRadF);
  for (int round = 0; round < p.max_supports; ++round) {
    std::vector<int> sample;
    int free = 0;
    for (int i = 0; i < n; ++i)
      if (!taken[i] && std::isfinite(g.normals[i].x())) {
        if (free++ % 4 == 0) sample.push_back(i);
      }
    if (free < p.support_min_size) break;
    RansacOptions o;
    o.distance = p.support_margin;
    o.iterations = 100;
    o.seed = p.seed + static_cast<std::uint32_t>(round);
    const PlaneFit fit = ransacPlane(cloud, sample, o);
    if (!fit.valid()) break;
    Eigen::Vector4f plane = fit.coefficients;
    std::vector<char> in(n, 0);
    auto collect = [&](const Eigen::Vector4f& pl) {
      int count = 0;
      for (int i = 0; i < n; ++i) {
        const auto& q = cloud.points[i];
        const float d = pl[0] * q.x + pl[1] * q.y + pl[2] * q.z + pl[3];
        const Eigen::Vector3f& nv = g.normals[i];
        in[i] = !taken[i] && std::abs(d) <= p.support_margin &&
                (!std::isfinite(nv.x()) || std::abs(nv.dot(pl.head<3>())) >= cos_s);
        count += in[i];
      }
      return count;
    };
    if (collect(plane) < p.support_min_size) break;
    // Connected pieces of the inliers; only large ones are support (a box face in line with the
    // plane elsewhere is not).
    std::vector<int> comp(n, -1), queue, keep;
    for (int s = 0; s < n; ++s) {
      if (!in[s] || comp[s] >= 0) continue;
      queue.assign(1, s);
      comp[s] = s;
      for (std::size_t h = 0; h < queue.size(); ++h)
        for (const int* j = nb.begin(queue[h]); j != nb.end(queue[h]); ++j)
          if (in[*j] && comp[*j] < 0) {
            comp[*j] = s;
            queue.push_back(*j);
          }
      if (static_cast<int>(queue.size()) >= p.support_min_size) keep.insert(keep.end(), queue.begin(), queue.end());
    }
    if (keep.empty()) break;
    std::sort(keep.begin(), keep.end());
    plane = fitPlaneLeastSquares(cloud, keep);
    if (plane[3] < 0) plane = -plane;  // normal towards the sensor
    for (int i : keep) taken[i] = 1;
    g.support_voxels.push_back(keep);
    g.support_planes.push_back(plane);
  }
  for (int i = 0; i < n; ++i)
    if (taken[i]) g.voxel_patch[i] = -1;
  if (!g.support_planes.empty()) {
    // The largest support defines "up" (its normal faces the sensor, which looks down on it).
    std::size_t best = 0;
    for (std::size_t s = 1; s < g.support_voxels.size(); ++s)
      if (g.support_voxels[s].size() > g.support_voxels[best].size()) best = s;
    g.up = g.support_planes[best].head<3>();
    g.support_d = g.support_planes[best][3];
    g.has_support = true;
  }
}

/// Region growing into small smooth patches (see PatchParams).
void growPatches(PatchGraph& g, const Neighbours& nb, const PatchParams& p) {
  const Cloud& cloud = *g.pre.cloud;
  const int n = static_cast<int>(cloud.size());
  const float cos_n = std::cos(p.normal_angle * kDegToRadF), cos_seed = std::cos(p.seed_angle * kDegToRadF);
  const float c2 = p.colour * p.colour;
  std::vector<int> queue;
  int patches = 0;
  for (int s = 0; s < n; ++s) {
    if (g.voxel_patch[s] != -2) continue;
    const int id = patches++;
    g.voxel_patch[s] = id;
    queue.assign(1, s);
    const Eigen::Vector3f ns = g.normals[s];
    const bool seed_ok = std::isfinite(ns.x());
    Eigen::Vector3f csum(cloud.points[s].r, cloud.points[s].g, cloud.points[s].b);
    for (std::size_t h = 0; h < queue.size() && static_cast<int>(queue.size()) < p.max_patch; ++h) {
      const int q = queue[h];
      const Eigen::Vector3f& nq = g.normals[q];
      for (const int* jp = nb.begin(q); jp != nb.end(q) && static_cast<int>(queue.size()) < p.max_patch; ++jp) {
        const int j = *jp;
        if (g.voxel_patch[j] != -2) continue;
        const Eigen::Vector3f& nj = g.normals[j];
        if (std::isfinite(nj.x())) {
          if (std::isfinite(nq.x()) && nq.dot(nj) < cos_n) continue;
          if (seed_ok && ns.dot(nj) < cos_seed) continue;
        }
        const auto& pj = cloud.points[j];
        const Eigen::Vector3f mean = csum / float(queue.size());
        const Eigen::Vector3f cj(pj.r, pj.g, pj.b);
        if ((cj - mean).squaredNorm() > c2) continue;
        g.voxel_patch[j] = id;
        csum += cj;
        queue.push_back(j);
      }
    }
  }
  // Tiny patches (speckle, edges) join the neighbouring patch they touch most.
  std::vector<int> size(patches, 0);
  for (int i = 0; i < n; ++i)
    if (g.voxel_patch[i] >= 0) ++size[g.voxel_patch[i]];
  std::vector<int> target(patches);
  std::iota(target.begin(), target.end(), 0);
  {
    std::vector<std::map<int, int>> touch(patches);
    for (int i = 0; i < n; ++i) {
      const int a = g.voxel_patch[i];
      if (a < 0 || size[a] >= p.min_patch) continue;
      for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
        const int b = g.voxel_patch[*j];
        if (b >= 0 && b != a && size[b] >= p.min_patch) ++touch[a][b];
      }
    }
    for (int a = 0; a < patches; ++a) {
      int best = -1, cnt = 0;
      for (const auto& [b, c] : touch[a])
        if (c > cnt) {
          cnt = c;
          best = b;
        }
      if (best >= 0) target[a] = best;
    }
  }
  // Dense renumbering in order of first voxel.
  std::vector<int> dense(patches, -1);
  int m = 0;
  for (int i = 0; i < n; ++i) {
    int& v = g.voxel_patch[i];
    if (v < 0) continue;
    const int t = target[v];
    if (size[t] < p.min_patch && t == v && size[v] < 2) {  // isolated single voxels are noise
      v = -2;
      continue;
    }
    if (dense[t] < 0) dense[t] = m++;
    v = dense[t];
  }
  g.patch_voxels.assign(m, {});
  for (int i = 0; i < n; ++i)
    if (g.voxel_patch[i] >= 0) g.patch_voxels[g.voxel_patch[i]].push_back(i);
}

void describePatches(PatchGraph& g) {
  const Cloud& cloud = *g.pre.cloud;
  g.patches.resize(g.patch_voxels.size());
  for (std::size_t k = 0; k < g.patch_voxels.size(); ++k) {
    const auto& idx = g.patch_voxels[k];
    Patch& P = g.patches[k];
    P.size = static_cast<int>(idx.size());
    const Moments m = momentsOf(cloud, idx);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(m.cov);
    P.centroid = m.mean.cast<float>();
    P.normal = es.eigenvectors().col(0).cast<float>().normalized();
    if (P.normal.dot(P.centroid) > 0) P.normal = -P.normal;
    P.plane_rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
    Eigen::Vector3f nsum(0, 0, 0), csum(0, 0, 0);
    Eigen::Matrix3f nn = Eigen::Matrix3f::Zero();
    P.rg_hist.assign(36, 0.f);
    P.int_hist.assign(8, 0.f);
    float bottom = INFINITY;
    int with_normal = 0;
    for (int i : idx) {
      const auto& q = cloud.points[i];
      const Eigen::Vector3f& nv = g.normals[i];
      if (std::isfinite(nv.x())) {
        nsum += nv;
        nn.noalias() += nv * nv.transpose();
        ++with_normal;
      }
      csum += Eigen::Vector3f(q.r, q.g, q.b);
      const float sum = float(q.r) + float(q.g) + float(q.b) + 1e-3f;
      const int rb = std::min(5, int(6.f * q.r / sum)), gb = std::min(5, int(6.f * q.g / sum));
      P.rg_hist[rb * 6 + gb] += 1;
      P.int_hist[std::min(7, int(sum / 3.f / 32.f))] += 1;
      bottom = std::min(bottom, g.up.dot(q.getVector3fMap()) + g.support_d);
    }
    for (float& v : P.rg_hist) v /= float(idx.size());
    for (float& v : P.int_hist) v /= float(idx.size());
    P.mean_normal = with_normal ? Eigen::Vector3f(nsum / float(with_normal)) : P.normal;
    P.curvature = with_normal ? 1.f - P.mean_normal.norm() : 0.f;
    P.colour = csum / float(idx.size());
    P.intensity = P.colour.sum() / 3.f;
    P.height = g.up.dot(P.centroid) + g.support_d;
    P.bottom = bottom;
    P.up_cos = std::abs(P.normal.dot(g.up));
    P.depth = P.centroid.z();
    // Cylinder: the normals of a cylinder are perpendicular to its axis, so the axis is the
    // direction least represented in the normals; then a circle fit (Kasa) in the plane across it.
    if (with_normal >= 15 && P.curvature > 0.01f) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> en;
      en.computeDirect(nn);
      const Eigen::Vector3f axis = en.eigenvectors().col(0).normalized();
      Eigen::Vector3f u = axis.unitOrthogonal(), v = axis.cross(u);
      KasaCircleFit fit;
      for (int i : idx) {
        const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - P.centroid;
        fit.add(d.dot(u), d.dot(v));
      }
      Eigen::Vector2d centre;
      double r2 = 0;
      if (fit.solve(centre, r2)) {
        const double cx = centre.x(), cy = centre.y();
        const double r = std::sqrt(r2);
        if (r >= 0.01 && r <= 0.4) {
          P.cylinder = true;
          P.axis = axis;
          P.axis_point = P.centroid + float(cx) * u + float(cy) * v;
          P.radius = float(r);
          double e = 0;
          for (int i : idx) {
            const Eigen::Vector3f d = cloud.points[i].getVector3fMap() - P.axis_point;
            const float rr = (d - d.dot(axis) * axis).norm();
            e += double(rr - P.radius) * double(rr - P.radius);
          }
          P.cylinder_rms = float(std::sqrt(e / double(idx.size())));
        }
      }
    }
  }
}

/// RMS distance of (up to 64 evenly spaced) voxels of `b` to the plane of `a`.
float planeResidual(const PatchGraph& g, const Patch& a, const std::vector<int>& b) {
  const Cloud& c = *g.pre.cloud;
  const std::size_t step = std::max<std::size_t>(1, b.size() / 64);
  double e = 0;
  int k = 0;
  for (std::size_t t = 0; t < b.size(); t += step, ++k) {
    const float d = a.normal.dot(c.points[b[t]].getVector3fMap() - a.centroid);
    e += double(d) * d;
  }
  return float(std::sqrt(e / std::max(1, k)));
}

float cylinderResidual(const PatchGraph& g, const Patch& a, const std::vector<int>& b) {
  if (!a.cylinder) return 0.2f;
  const Cloud& c = *g.pre.cloud;
  const std::size_t step = std::max<std::size_t>(1, b.size() / 64);
  double e = 0;
  int k = 0;
  for (std::size_t t = 0; t < b.size(); t += step, ++k) {
    const Eigen::Vector3f d = c.points[b[t]].getVector3fMap() - a.axis_point;
    const float rr = (d - d.dot(a.axis) * a.axis).norm() - a.radius;
    e += double(rr) * rr;
  }
  return std::min(0.2f, float(std::sqrt(e / std::max(1, k))));
}

/// Pairs of touching patches, from the voxel neighbour graph.
void touchingPairs(PatchGraph& g, const Neighbours& nb, std::unordered_map<std::uint64_t, int>& index) {
  const Cloud& cloud = *g.pre.cloud;
  const int n = static_cast<int>(cloud.size());
  for (int i = 0; i < n; ++i) {
    const int a = g.voxel_patch[i];
    if (a < 0) continue;
    for (const int* jp = nb.begin(i); jp != nb.end(i); ++jp) {
      const int j = *jp;
      const int b = g.voxel_patch[j];
      if (b <= a) continue;  // each unordered voxel pair once, from the lower patch's side
      const std::uint64_t key = std::uint64_t(a) << 32 | std::uint64_t(b);
      auto [it, inserted] = index.try_emplace(key, static_cast<int>(g.pairs.size()));
      if (inserted) {
        PatchPair pp;
        pp.a = a;
        pp.b = b;
        g.pairs.push_back(pp);
      }
      PatchPair& pp = g.pairs[it->second];
      const auto& pi = cloud.points[i];
      const auto& pj = cloud.points[j];
      const Eigen::Vector3f &ni = g.normals[i], &nj = g.normals[j];
      ++pp.contact;
      if (std::isfinite(ni.x()) && std::isfinite(nj.x())) {
        pp.cos_sum += ni.dot(nj);
        // LCCP's convexity: the normals open away from each other along the connection.
        pp.convex += (ni - nj).dot(pi.getVector3fMap() - pj.getVector3fMap()) > 0 ? 1.0 : 0.0;
      } else {
        pp.cos_sum += 1;
        pp.convex += 0.5;
      }
      pp.dz_sum += std::abs(pi.z - pj.z);
      pp.colour_sum += (Eigen::Vector3f(pi.r, pi.g, pi.b) - Eigen::Vector3f(pj.r, pj.g, pj.b)).norm();
    }
  }
}

/// Steepest depth change (depth per lateral metre, about 72 deg from the image plane) of a surface
/// taken to run on behind an occluder between two patches.
constexpr float kMaxHiddenSlope = 3.f;

/// Pairs that an occluder or a depth shadow separates: along every image row and column, two
/// patch pixels whose in-between pixels are all invalid (shadow, no return) or nearer than both
/// ends by occluder_depth. Only the organized image shows this. Each line also tells whether a
/// surface can continue behind the gap (kMaxHiddenSlope).
void occludedPairs(PatchGraph& g, const Scan& scan, const PatchParams& p, std::unordered_map<std::uint64_t, int>& index) {
  const Cloud& in = *scan.cloud;
  if (in.height <= 1 || g.pre.point_to_voxel.size() != in.size()) return;
  const int W = static_cast<int>(in.width), H = static_cast<int>(in.height);
  // Depth and owner of every pixel in two flat arrays: the column scans stride through these
  // 4-byte values instead of whole points.
  const int N = W * H;
  std::vector<float> depth(N);
  std::vector<int> owner(N);  // -3 invalid/cropped, -1 support, -2 unused, >=0 patch
#pragma omp parallel for schedule(static)
  for (int pix = 0; pix < N; ++pix) {
    const float z = in.points[pix].z;
    const int v = g.pre.point_to_voxel[pix];
    depth[pix] = z;
    owner[pix] = !std::isfinite(z) || v < 0 ? -3 : g.voxel_patch[v];
  }
  struct Crossing {
    int lo, hi, gap;
    float d3, dz;
    bool continues;  // a surface can run on hidden behind the occluder between the two ends
  };
  auto scanLine = [&](int start, int stride, int count, std::vector<Crossing>& out) {
    int anchor = -1000, anchor_pix = -1, gap = 0;
    float anchor_z = 0, gap_max = -INFINITY;
    for (int k = 0; k < count; ++k) {
      const int pix = start + k * stride;
      const float qz = depth[pix];
      if (!std::isfinite(qz)) {
        ++gap;
        continue;
      }
      const int o = owner[pix];
      if (o == anchor && gap == 0) {
        anchor_z = qz;
        anchor_pix = pix;
        continue;
      }
      if (anchor != -1000 && qz < anchor_z - p.occluder_depth) {  // nearer than the anchor: may occlude it
        ++gap;
        gap_max = std::max(gap_max, qz);
        continue;
      }
      if (anchor >= 0 && o >= 0 && o != anchor && gap > 0 && gap_max < std::min(anchor_z, qz) - p.occluder_depth) {
        const PointT& a = in.points[anchor_pix];
        const PointT& q = in.points[pix];
        const float d3 = (a.getVector3fMap() - q.getVector3fMap()).norm();
        // The occluder's width between the two rays, at the nearer end's depth: the angle between
        // them times that depth, so no focal length or image size enters.
        const float angle = (Eigen::Vector2f(a.x / a.z, a.y / a.z) - Eigen::Vector2f(q.x / q.z, q.y / q.z)).norm();
        const float width = angle * std::min(std::abs(a.z), std::abs(q.z));  // a cloud not in the sensor frame may have z < 0
        // A surface hidden behind the occluder spans that angle at its own (farther) depth; one end
        // far behind the other across a narrow gap is no such surface but a silhouette: the nearer
        // end's object hides what lies behind it (a box behind a box, seen across the shadow at the
        // front one's edge).
        const float hidden = angle * std::max(std::abs(a.z), std::abs(q.z));
        const bool continues = std::abs(a.z - q.z) <= kMaxHiddenSlope * hidden + p.occluder_depth;
        if (width <= p.occluder_width && d3 <= p.max_gap_distance)
          out.push_back({std::min(anchor, o), std::max(anchor, o), gap, d3, std::abs(a.z - q.z), continues});
      }
      anchor = o;
      anchor_z = qz;
      anchor_pix = pix;
      gap = 0;
      gap_max = -INFINITY;
    }
  };
  // Rows and columns scan in parallel; their crossings are summed rows first, each in scan
  // order, so the sums come out bit for bit the same as from one sequential scan.
  std::vector<Crossing> rows, cols;
#pragma omp parallel sections
  {
#pragma omp section
    for (int y = 0; y < H; ++y) scanLine(y * W, 1, W, rows);
#pragma omp section
    for (int x = 0; x < W; ++x) scanLine(x, W, H, cols);
  }
  for (const std::vector<Crossing>* list : {&rows, &cols})
    for (const Crossing& c : *list) {
      const std::uint64_t key = std::uint64_t(c.lo) << 32 | std::uint64_t(c.hi);
      auto [it, inserted] = index.try_emplace(key, static_cast<int>(g.pairs.size()));
      if (inserted) {
        PatchPair pp;
        pp.a = c.lo;
        pp.b = c.hi;
        g.pairs.push_back(pp);
      }
      PatchPair& pp = g.pairs[it->second];
      ++pp.occluded_lines;
      pp.continuing_lines += c.continues;
      pp.gap_px += c.gap;
      pp.gap_3d += c.d3;
      pp.gap_dz += c.dz;
    }
}

}  // namespace

// The features of a pair (a, b), one column each; "local" ones are measured on the voxel pairs
// across the shared boundary, the others on the whole patches. For pairs that only an occluder
// separates, the local ones fall back to their whole-patch counterparts.
const std::vector<std::string>& featureNames() {
  static const std::vector<std::string> names = {
      "adjacent",              // 1 when the patches touch in 3-D, 0 when only an occluded gap relates them
      "log_contact",           // log(1 + voxel neighbour pairs across the boundary)
      "log_occluded_lines",    // log(1 + image rows/columns crossing an occluded gap between them, in lines of a 640-wide image)
      "gap_px",                // mean length of those gaps (pixels of a 640-wide image; 0 without)
      "gap_3d",                // mean 3-D distance across those gaps (m; 0 without)
      "centroid_distance",     // m
      "rg_similarity",         // Bhattacharyya coefficient of the rg-chromaticity histograms
      "intensity_similarity",  // Bhattacharyya coefficient of the intensity histograms
      "colour_difference",     // |mean RGB a - mean RGB b| / 255
      "intensity_difference",  // |mean intensity a - b| / 255
      "local_colour_difference",  // mean RGB distance of voxel pairs across the boundary / 255
      "normal_cos",            // |n_a . n_b| of the patches' planes
      "local_normal_cos",      // mean voxel-normal dot product across the boundary
      "local_convexity",       // fraction of boundary voxel pairs whose normals open away (convex, LCCP)
      "patch_convexity",       // (m_a - m_b) . (c_a - c_b) / |c_a - c_b| with mean voxel normals m
      "curvature_min",         // 1 - |mean voxel normal| of the flatter patch
      "curvature_max",         // the same of the more curved patch
      "coplanarity",           // RMS distance of one patch to the other's plane, the smaller way round (m)
      "cocylindricity",        // RMS distance of one patch to the other's fitted cylinder (m; 0.2 without)
      "depth_step",            // mean |dz| across the boundary or the gap (m)
      "log_size_min",          // log(1 + voxels) of the smaller patch
      "log_size_max",          // of the larger
      "height_min",            // lower centroid height above the dominant support (m)
      "height_difference",     // |height a - height b| (m)
      "bottom_difference",     // |lowest voxel a - lowest voxel b| above the support (m)
      "bottom_max",            // the higher of the two lowest voxels (m): standing on the support or not
      "plane_rms_max",         // the less planar patch's RMS plane distance (m)
      "up_cos_min",            // |n . up| of the more vertical patch
      "up_cos_max",            // of the more horizontal patch
  };
  return names;
}

const ParameterBinding<PatchParams>& patchBinding() {
  using P = PatchParams;
  static const auto binding = [] {
    ParameterBinding<P> b;
    b.number(&P::normal_angle, "patch_normal_angle", "Patch normal angle", "deg", 1, 60, 0.5, 12,
             "Neighbouring voxels join one surface patch when their normals differ by less than this.")
        .number(&P::seed_angle, "patch_seed_angle", "Patch bending", "deg", 5, 90, 1, 40,
                "Every voxel of a patch has its normal within this angle of the patch's first voxel (limits how far a patch bends).")
        .number(&P::colour, "patch_colour", "Patch colour tolerance", "RGB", 5, 442, 1, 45,
                "A voxel joins a patch when its colour is closer than this to the patch's mean colour (0-255 RGB).")
        .number(&P::max_patch, "patch_max_size", "Maximum patch size", "voxels", 20, 100000, 10, 700,
                "Patches stop growing at this size, so a wrong patch can never hold much of two objects.")
        .number(&P::min_patch, "patch_min_size", "Minimum patch size", "voxels", 1, 100, 1, 6,
                "Smaller patches join the neighbouring patch they touch most.")
        .number(&P::support_margin, "support_margin", "Support margin", "m", 0.002, 0.1, 0.001, 0.015,
                "RANSAC inlier distance of support planes (table, shelf, floor).")
        .number(&P::support_min_size, "support_min_size", "Support minimum size", "voxels", 100, 1000000, 50, 1500,
                "A connected plane surface with at least this many voxels is support, not an object.")
        .number(&P::occluder_width, "occluder_width", "Occluder width", "m", 0.01, 1, 0.01, 0.15,
                "Two patches that an occluder or a depth shadow separates in the image are related when it is at most "
                "this wide (measured at the nearer patch's depth; 0.15 m is 80 pixels of a Kinect at 1 m).")
        .number(&P::occluder_depth, "occluder_depth", "Occluder depth", "m", 0.005, 0.5, 0.005, 0.03,
                "Gap pixels count as occluder when nearer than both patches by this much.")
        .number(&P::seed, "seed", "Random seed", "", 0, 1000000, 1, 1, "Seed of the RANSAC support planes.");
    return b;
  }();
  return binding;
}

std::vector<ParameterSpec> patchSpecs() { return patchBinding().specs(); }

PatchParams patchParams(const ParameterSet& s) {
  PatchParams p = patchBinding().read(s);
  p.pre = preprocessParams(s);
  p.adjacency = std::max(0.005f, 1.6f * p.pre.leaf);
  return p;
}

PatchGraph buildPatchGraph(const Scan& scan, const PatchParams& params, Segmentation* timings) {
  PatchGraph g;
  Stopwatch sw;
  auto lap = [&](const char* stage) {
    const double ms = sw.lap();
    if (timings) timings->addTiming(stage, ms);
  };
  g.pre = preprocess(*scan.cloud, params.pre);
  g.up = scan.up.normalized();
  lap("preprocess");
  const Cloud& cloud = *g.pre.cloud;
  const int n = static_cast<int>(cloud.size());
  g.features.cols = static_cast<int>(featureNames().size());
  if (n < 4) return g;
  const Neighbours nb = neighbours(cloud, params.adjacency);
  g.normals = graphNormals(cloud, nb);
  lap("normals");
  g.voxel_patch.assign(n, -2);
  findSupports(g, nb, params);
  if (!g.has_support) g.support_d = 0;
  lap("support");
  growPatches(g, nb, params);
  describePatches(g);
  lap("patches");
  std::unordered_map<std::uint64_t, int> index;
  touchingPairs(g, nb, index);
  occludedPairs(g, scan, params, index);
  std::sort(g.pairs.begin(), g.pairs.end(), [](const PatchPair& x, const PatchPair& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  const int F = g.features.cols;
  g.features.rows = static_cast<int>(g.pairs.size());
  g.features.data.assign(static_cast<std::size_t>(g.features.rows) * F, 0.f);
  g.weights.resize(g.pairs.size());
  // Counts of image lines and pixels are expressed in pixels of a 640-wide image (Kinect v1, the
  // training scans): a 320x240 scan crosses a gap on half the lines with half the pixels, and the
  // model should see the same relation.
  const double px = scan.cloud->width > 1 && scan.cloud->height > 1 ? 640.0 / scan.cloud->width : 1.0;
  // One feature row per pair, each from its own two patches.
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t k = 0; k < g.pairs.size(); ++k) {
    const PatchPair& pp = g.pairs[k];
    const Patch &A = g.patches[pp.a], &B = g.patches[pp.b];
    float* f = g.features.data.data() + k * F;
    const bool adj = pp.contact > 0;
    const double lines = std::max(1, pp.occluded_lines);
    const float colour_diff = (A.colour - B.colour).norm() / 255.f;
    const float ncos = std::abs(A.normal.dot(B.normal));
    const Eigen::Vector3f dc = A.centroid - B.centroid;
    const float dist = dc.norm();
    f[0] = adj ? 1.f : 0.f;
    f[1] = std::log1p(float(pp.contact));
    f[2] = std::log1p(float(pp.occluded_lines * px));
    f[3] = pp.occluded_lines ? float(pp.gap_px / lines * px) : 0.f;
    f[4] = pp.occluded_lines ? float(pp.gap_3d / lines) : 0.f;
    f[5] = dist;
    f[6] = bhattacharyya(A.rg_hist, B.rg_hist);
    f[7] = bhattacharyya(A.int_hist, B.int_hist);
    f[8] = colour_diff;
    f[9] = std::abs(A.intensity - B.intensity) / 255.f;
    f[10] = adj ? float(pp.colour_sum / pp.contact) / 255.f : colour_diff;
    f[11] = ncos;
    f[12] = adj ? float(pp.cos_sum / pp.contact) : A.mean_normal.normalized().dot(B.mean_normal.normalized());
    f[13] = adj ? float(pp.convex / pp.contact) : 0.5f;
    f[14] = dist > 1e-6f ? (A.mean_normal - B.mean_normal).dot(dc) / dist : 0.f;
    f[15] = std::min(A.curvature, B.curvature);
    f[16] = std::max(A.curvature, B.curvature);
    f[17] = std::min(planeResidual(g, A, g.patch_voxels[pp.b]), planeResidual(g, B, g.patch_voxels[pp.a]));
    f[18] = std::min(cylinderResidual(g, A, g.patch_voxels[pp.b]), cylinderResidual(g, B, g.patch_voxels[pp.a]));
    f[19] = adj ? float(pp.dz_sum / pp.contact) : float(pp.gap_dz / lines);
    f[20] = std::log1p(float(std::min(A.size, B.size)));
    f[21] = std::log1p(float(std::max(A.size, B.size)));
    f[22] = std::min(A.height, B.height);
    f[23] = std::abs(A.height - B.height);
    f[24] = std::abs(A.bottom - B.bottom);
    f[25] = std::max(A.bottom, B.bottom);
    f[26] = std::max(A.plane_rms, B.plane_rms);
    f[27] = std::min(A.up_cos, B.up_cos);
    f[28] = std::max(A.up_cos, B.up_cos);
    for (int c = 0; c < F; ++c)
      if (!std::isfinite(f[c])) f[c] = 0.f;
    // A gap is evidence for the grouping only where a surface can run on behind the occluder.
    // Where most lines between two patches cross silhouettes instead (the nearer patch hides
    // the other; a line near a corner may pass), the gap counts for nothing. The features keep
    // every line, so models train on the same pairs as before.
    const int evidence = 2 * pp.continuing_lines >= pp.occluded_lines ? pp.occluded_lines : 0;
    g.weights[k] = std::sqrt(double(pp.contact) + evidence * px);
  }
  lap("relations");
  return g;
}

void patchGroundTruth(const Scan& scan, const PatchGraph& g, std::vector<std::uint32_t>& object, std::vector<float>& purity) {
  const std::size_t m = g.patches.size();
  object.assign(m, 0);
  purity.assign(m, 0.f);
  if (!scan.hasGroundTruth()) return;
  const auto gt = scan.groundTruthObjects();
  std::vector<std::map<std::uint32_t, int>> votes(m);
  for (std::size_t i = 0; i < gt.size() && i < g.pre.point_to_voxel.size(); ++i) {
    const int v = g.pre.point_to_voxel[i];
    if (v < 0) continue;
    const int p = g.voxel_patch[v];
    if (p >= 0) ++votes[p][gt[i]];
  }
  for (std::size_t p = 0; p < m; ++p) {
    int total = 0, best = 0;
    for (const auto& [id, c] : votes[p]) {
      total += c;
      if (c > best) {
        best = c;
        object[p] = id;
      }
    }
    purity[p] = total ? float(best) / float(total) : 0.f;
  }
}

}  // namespace rasor::grouping
