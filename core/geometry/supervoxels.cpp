#include "core/geometry/supervoxels.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <omp.h>
#include <unordered_map>

#include "core/common/two_threads.h"
#include "core/geometry/cell_index.h"

namespace rasor {

namespace {

/// Voxel loops of at least this many voxels run on the OpenMP team (normals, growth rounds).
constexpr int kParallelVoxels = 1000;

/// Smallest-variance direction of the covariance `cov`, facing the sensor at the origin from `p`;
/// zero when the points do not span a plane.
Eigen::Vector3f planeNormalOf(const Eigen::Matrix3f& cov, const Eigen::Vector3f& p) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
  es.computeDirect(cov);
  // A line or a point has two vanishing eigenvalues: no plane.
  if (!(es.eigenvalues()(1) > 1e-12f)) return Eigen::Vector3f::Zero();
  Eigen::Vector3f n = es.eigenvectors().col(0);
  const float len = n.norm();
  if (!(len > 0.f)) return Eigen::Vector3f::Zero();
  n /= len;
  return n.dot(p) > 0.f ? Eigen::Vector3f(-n) : n;
}

/// The voxels in cell order with their 26-neighbourhoods (positions of cellOrder(), self excluded).
struct VoxelAdjacency {
  std::vector<int> cloud_index;       ///< position -> cloud point
  std::vector<Eigen::Vector3f> xyz;   ///< m
  std::vector<Eigen::Vector3f> rgb;   ///< 0..255
  std::vector<std::uint32_t> start;   ///< position -> first entry in `neighbours` (plus one at the end)
  std::vector<std::uint32_t> neighbours;
  std::size_t size() const { return xyz.size(); }
};

/// Cloud index -> position in `a` (-1 for points not in it): CellIndex's radius queries answer in
/// cloud indices, the per-voxel arrays are in positions.
std::vector<std::int32_t> positionOfCloudIndex(const VoxelAdjacency& a, std::size_t cloud_size) {
  std::vector<std::int32_t> position(cloud_size, -1);
  for (std::size_t q = 0; q < a.size(); ++q) position[a.cloud_index[q]] = static_cast<std::int32_t>(q);
  return position;
}

VoxelAdjacency buildAdjacency(const Cloud& cloud, const CellIndex& grid) {
  VoxelAdjacency a;
  a.cloud_index = grid.cellOrder();
  const std::size_t n = a.cloud_index.size();
  a.xyz.resize(n);
  a.rgb.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    const auto& p = cloud.points[a.cloud_index[q]];
    a.xyz[q] = p.getVector3fMap();
    a.rgb[q] = Eigen::Vector3f(p.r, p.g, p.b);
  }
  a.start.assign(n + 1, 0);
  // Cells that touch hold voxels up to 3.5 edges apart. Beyond 1.5 edges (a face neighbour is
  // about 1, a corner neighbour 1.7) two voxels are mostly a surface and a stray "veil" voxel at
  // a depth jump, which would connect a foreground object to what lies behind it.
  const float r2 = 2.25f * grid.cell() * grid.cell();
  // Two runs of cell layers, one thread each, with about half the voxels each; positions follow
  // the layers, so the second run's lists are appended to the first's.
  int mid = 0;
  while (mid < grid.layers() && grid.layerStart(mid) < n / 2) ++mid;
  std::vector<std::uint32_t> part[2];
  std::uint32_t count[2] = {0, 0};
  inTwoParts(static_cast<int>(n) >= kParallelVoxels, [&](int k) {
    // Written without branching on the distance test: every candidate is stored and the count
    // advances only for the kept ones, so the array needs room for all of a voxel's candidates.
    std::vector<std::uint32_t>& nb = part[k];
    nb.resize(n * 8 + 64);
    std::uint32_t c = 0;
    grid.sweepPositions(
        1,
        [&](std::uint32_t pos, auto&& ranges) {
          std::size_t candidates = 0;
          ranges([&](std::uint32_t lo, std::uint32_t hi) { candidates += hi - lo; });
          if (c + candidates > nb.size()) nb.resize(2 * (c + candidates));
          std::uint32_t* const out = nb.data();
          const Eigen::Vector3f p = a.xyz[pos];
          ranges([&](std::uint32_t lo, std::uint32_t hi) {
            for (std::uint32_t q = lo; q < hi; ++q) {
              out[c] = q;
              c += (q != pos) & ((a.xyz[q] - p).squaredNorm() <= r2) ? 1 : 0;
            }
          });
            a.start[pos + 1] = c;  // relative to the run; the second run's are shifted below
          },
          k == 0 ? 0 : mid, k == 0 ? mid : -1);
      count[k] = c;
  });
  const std::uint32_t first = mid < grid.layers() ? grid.layerStart(mid) : static_cast<std::uint32_t>(n);
  for (std::size_t pos = first; pos < n; ++pos) a.start[pos + 1] += count[0];
  a.neighbours = std::move(part[0]);
  a.neighbours.resize(count[0]);
  a.neighbours.insert(a.neighbours.end(), part[1].begin(), part[1].begin() + count[1]);
  return a;
}

/// Voxel normals as PCL's supervoxels estimate them: the plane through the voxel, every
/// neighbour (the voxel itself included) and every neighbour's neighbours, with repeats, i.e.
/// M(v) + B(v) + sum of B(q) over q in N(v) + v, where B(q) is the 27-box of q. With `owner`,
/// only voxels of the voxel's own supervoxel count (PCL's refinement).
std::vector<Eigen::Vector3f> voxelNormals(const VoxelAdjacency& a, const std::vector<std::int32_t>* owner) {
  const int n = static_cast<int>(a.size());
  std::vector<Eigen::Vector3f> normals(n);
  if (n == 0) return normals;
  // Sums in double about one reference point (the first voxel): a neighbourhood's moments are
  // then plain sums of its members' box sums, with no shift per term, and double keeps a 2 cm
  // patch's spread exact at a metre from the reference.
  const Eigen::Vector3d ref = a.xyz[0].cast<double>();
  struct Sums {
    double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    void add(const Eigen::Vector3d& d) {
      n += 1, x += d.x(), y += d.y(), z += d.z();
      xx += d.x() * d.x(), xy += d.x() * d.y(), xz += d.x() * d.z();
      yy += d.y() * d.y(), yz += d.y() * d.z(), zz += d.z() * d.z();
    }
    void add(const Sums& o) {
      n += o.n, x += o.x, y += o.y, z += o.z;
      xx += o.xx, xy += o.xy, xz += o.xz, yy += o.yy, yz += o.yz, zz += o.zz;
    }
  };
  std::vector<Eigen::Vector3d> rel(n);
  for (int v = 0; v < n; ++v) rel[v] = a.xyz[v].cast<double>() - ref;
  auto same = [&](int v, std::uint32_t q) { return !owner || (*owner)[q] == (*owner)[v]; };
  std::vector<Sums> box(n);
  // Every voxel's sums and normal depend on its own neighbourhood only: the same on any team.
#pragma omp parallel for schedule(static) if (n >= kParallelVoxels)
  for (int v = 0; v < n; ++v) {
    Sums m;
    m.add(rel[v]);
    for (std::uint32_t k = a.start[v]; k < a.start[v + 1]; ++k) {
      const std::uint32_t q = a.neighbours[k];
      if (same(v, q)) m.add(rel[q]);
    }
    box[v] = m;
  }
#pragma omp parallel for schedule(static) if (n >= kParallelVoxels)
  for (int v = 0; v < n; ++v) {
    Sums m = box[v];  // B(v), the term of v as its own neighbour
    m.add(rel[v]);    // M(v)
    m.add(box[v]);
    for (std::uint32_t k = a.start[v]; k < a.start[v + 1]; ++k) {
      const std::uint32_t q = a.neighbours[k];
      if (same(v, q)) m.add(box[q]);
    }
    if (m.n < 3) {
      normals[v] = Eigen::Vector3f::Zero();
      continue;
    }
    const double inv = 1.0 / m.n;
    const Eigen::Vector3d mean(m.x * inv, m.y * inv, m.z * inv);
    Eigen::Matrix3d cov;
    cov << m.xx * inv, m.xy * inv, m.xz * inv, m.xy * inv, m.yy * inv, m.yz * inv, m.xz * inv, m.yz * inv, m.zz * inv;
    cov -= mean * mean.transpose();
    normals[v] = planeNormalOf(cov.cast<float>(), a.xyz[v]);
  }
  return normals;
}

/// Per owner id below `count`: the mean position and colour and the normalised sum of the normals
/// of the voxels it owns (-1: none), summed in position order so the floats do not depend on how
/// the owners came about. Ids that own nothing keep zero voxels.
std::vector<Supervoxel> meansOf(const VoxelAdjacency& a, const std::vector<Eigen::Vector3f>& normals,
                                const std::vector<std::int32_t>& owner, std::size_t count) {
  std::vector<Supervoxel> out(count);
  for (std::size_t v = 0; v < a.size(); ++v) {
    const std::int32_t t = owner[v];
    if (t < 0) continue;
    Supervoxel& c = out[t];
    c.centroid += a.xyz[v];
    c.rgb += a.rgb[v];
    c.normal += normals[v];
    ++c.voxels;
  }
  for (Supervoxel& c : out) {
    if (c.voxels == 0) continue;
    c.centroid /= static_cast<float>(c.voxels);
    c.rgb /= static_cast<float>(c.voxels);
    const float len = c.normal.norm();
    if (len > 0.f) c.normal /= len;
  }
  return out;
}

/// Growing supervoxels: owner and distance per voxel, centre per supervoxel.
class Growth {
 public:
  Growth(const VoxelAdjacency& a, const SupervoxelSettings& s, const std::vector<Eigen::Vector3f>& normals)
      : a_(a), s_(s), normals_(normals), owner_(a.size(), -1), dist_(a.size(), INFINITY) {
    inv_seed_ = 1.f / std::max(s.seed_resolution, 1e-6f);
  }

  /// Starts one supervoxel per seed position (id = index in `seeds`). `keep_centres`: the centres
  /// stay as they are for the first round (PCL's reseeding; `seeds` from nearestToCentres()).
  void seed(const std::vector<std::uint32_t>& seeds, bool keep_centres) {
    std::fill(owner_.begin(), owner_.end(), -1);
    std::fill(dist_.begin(), dist_.end(), INFINITY);
    const bool keep = keep_centres && centre_.size() == seeds.size();
    if (!keep) centre_.assign(seeds.size(), {});
    // As in PCL, a fresh supervoxel has no centre in its first round: it takes all the seed's
    // neighbours, its first centre is the mean of that 3 x 3 x 3 block (a seed's own normal is
    // noisy), and the seed and those first voxels stay open to any supervoxel that reaches them.
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      owner_[seeds[k]] = static_cast<std::int32_t>(k);
      dist_[seeds[k]] = std::numeric_limits<float>::max();
    }
  }

  /// Up to `rounds` synchronous rounds, centres updated after each; stops early once nothing
  /// changes. A round reads only the previous round's owners, so the visiting order does not
  /// matter. (Visiting only voxels near a boundary or a change saved nothing: with supervoxels
  /// of about 20 voxels nearly every voxel is near one. The exact form of that skip, a voxel
  /// whose owner, neighbours' owners and challengers' members all stayed as they were repeats
  /// its last outcome, skipped 3.9 % of the voxel visits on mosd/learn (15.6 % with
  /// refine_iterations=2): centres move every round. Its flag checks cost more than it saved, as
  /// did a per-supervoxel stamp instead of the list of challengers seen.)
  void grow(int rounds) {
    const std::size_t n = a_.size();
    std::vector<std::int32_t> next_owner(n);
    std::vector<float> next_dist(n);
    // Room for every neighbour plus the one written past the end (26 unless two voxels share a cell).
    std::uint32_t degree = 0;
    for (std::size_t v = 0; v < n; ++v) degree = std::max(degree, a_.start[v + 1] - a_.start[v]);
    const int count = static_cast<int>(n);
    // One scratch row per thread, allocated here: an exception may not leave an OpenMP region.
    const int team = count >= kParallelVoxels ? std::max(1, omp_get_max_threads()) : 1;
    std::vector<std::int32_t> seen_buffer(static_cast<std::size_t>(team) * (degree + 1));
    for (int r = 0; r < rounds; ++r) {
      bool changed = false;
#pragma omp parallel num_threads(team) reduction(|| : changed) if (team > 1)
      {
      std::int32_t* const seen = seen_buffer.data() + static_cast<std::size_t>(omp_get_thread_num()) * (degree + 1);
#pragma omp for schedule(static)
      for (int v = 0; v < count; ++v) {
        const std::int32_t own = owner_[v];
        std::int32_t best = -1;
        float best_d = INFINITY;
        // Each challenger once: a voxel rarely has more than three owners among its neighbours.
        int nseen = 0;
        // First the challengers (in order of first appearance), without branches on the owners.
        for (std::uint32_t k = a_.start[v]; k < a_.start[v + 1]; ++k) {
          const std::int32_t t = owner_[a_.neighbours[k]];
          bool again = t < 0 || t == own;
          for (int i = 0; i < nseen; ++i) again |= seen[i] == t;
          seen[nseen] = t;
          nseen += again ? 0 : 1;
        }
        for (int i = 0; i < nseen; ++i) {
          const std::int32_t t = seen[i];
          const float d = centre_[t].voxels ? distance(centre_[t], static_cast<int>(v)) : kNoCentre;
          if (d < best_d || (d == best_d && t < best)) best_d = d, best = t;
        }
        const bool steal = best >= 0 && best_d < dist_[v];
        next_owner[v] = steal ? best : own;
        next_dist[v] = steal ? best_d : dist_[v];
        changed = changed || steal;
      }
      }
      owner_.swap(next_owner);
      dist_.swap(next_dist);
      if (!changed) break;
      updateCentres();
    }
  }

  /// Per supervoxel: the member voxel nearest to its centroid (ties: the lower position); live ones only.
  std::vector<std::uint32_t> nearestToCentres() {
    std::vector<float> best(centre_.size(), INFINITY);
    std::vector<std::int64_t> at(centre_.size(), -1);
    for (std::size_t v = 0; v < a_.size(); ++v) {
      const std::int32_t t = owner_[v];
      if (t < 0) continue;
      const float d = (a_.xyz[v] - centre_[t].centroid).squaredNorm();
      if (d < best[t]) best[t] = d, at[t] = static_cast<std::int64_t>(v);
    }
    std::vector<std::uint32_t> seeds;
    std::vector<Centre> kept;
    for (std::size_t t = 0; t < centre_.size(); ++t)
      if (at[t] >= 0) {
        seeds.push_back(static_cast<std::uint32_t>(at[t]));
        kept.push_back(centre_[t]);
      }
    centre_.swap(kept);
    return seeds;
  }

  const std::vector<std::int32_t>& owner() const { return owner_; }
  std::size_t supervoxelCount() const { return centre_.size(); }
  void setNormals(std::vector<Eigen::Vector3f> n) { normals_ = std::move(n); }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }

  using Centre = Supervoxel;

 private:
  /// The distance to a supervoxel that has no centre yet: beyond any real one.
  static constexpr float kNoCentre = 1e30f;

  float distance(const Centre& c, int v) const {
    const float nd = 1.f - std::abs(c.normal.dot(normals_[v]));
    const float sd = (c.centroid - a_.xyz[v]).norm() * inv_seed_;
    float d = s_.normal_importance * nd + s_.spatial_importance * sd;
    if (s_.colour_importance != 0.f) d += s_.colour_importance * (c.rgb - a_.rgb[v]).norm() * (1.f / 255.f);
    return d;
  }

  void updateCentres() { centre_ = meansOf(a_, normals_, owner_, centre_.size()); }

  const VoxelAdjacency& a_;
  const SupervoxelSettings& s_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<std::int32_t> owner_;
  std::vector<float> dist_;
  std::vector<Centre> centre_;
  float inv_seed_ = 1.f;
};

/// Seed positions: per occupied seed cell (edge seed_resolution, on the voxel grid's lattice) the
/// voxel nearest to the cell centre, ordered by cell; kept when dense enough (see header).
std::vector<std::uint32_t> selectSeeds(const VoxelAdjacency& a, const CellIndex& grid, float edge, float seed) {
  const std::size_t n = a.size();
  const Eigen::Vector3f origin = grid.origin();
  const float inv = 1.f / seed;
  Eigen::Vector3i lo(INT32_MAX, INT32_MAX, INT32_MAX), hi(INT32_MIN, INT32_MIN, INT32_MIN);
  std::vector<Eigen::Vector3i> key(n);
  for (std::size_t v = 0; v < n; ++v) {
    key[v] = ((a.xyz[v] - origin) * inv).array().floor().cast<int>().matrix();
    lo = lo.cwiseMin(key[v]);
    hi = hi.cwiseMax(key[v]);
  }
  const Eigen::Vector3i dims = hi - lo + Eigen::Vector3i::Ones();
  auto linear = [&](const Eigen::Vector3i& k) {
    const Eigen::Vector3i d = k - lo;
    return (static_cast<std::uint64_t>(d.z()) * dims.y() + d.y()) * dims.x() + d.x();
  };
  struct Best {
    float d2 = INFINITY;
    std::uint32_t pos = 0;
  };
  auto better = [&](Best& b, std::size_t v) {
    const Eigen::Vector3f centre = origin + (key[v].cast<float>() + Eigen::Vector3f::Constant(0.5f)) * seed;
    const float d2 = (a.xyz[v] - centre).squaredNorm();
    if (d2 < b.d2) b = {d2, static_cast<std::uint32_t>(v)};  // positions ascend: ties keep the lower
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells;  // (seed cell, voxel)
  const std::uint64_t total = static_cast<std::uint64_t>(dims.x()) * dims.y() * dims.z();
  if (total <= (std::uint64_t(1) << 22)) {
    std::vector<Best> best(total);
    for (std::size_t v = 0; v < n; ++v) better(best[linear(key[v])], v);
    for (std::uint64_t c = 0; c < total; ++c)
      if (best[c].d2 < INFINITY) cells.emplace_back(c, best[c].pos);
  } else {  // a wide, sparse cloud: only occupied cells
    std::unordered_map<std::uint64_t, Best> best;
    for (std::size_t v = 0; v < n; ++v) better(best[linear(key[v])], v);
    for (const auto& [c, b] : best) cells.emplace_back(c, b.pos);
    std::sort(cells.begin(), cells.end());
  }
  // The seed is the voxel nearest to the cell centre anywhere, not only in the cell (as in PCL):
  // where a surface clips a cell's corner, that voxel lies in a neighbouring cell and is often
  // that cell's seed too, and the two seeds become one. This thins the seeds on slanted surfaces
  // to the density the lccp defaults were chosen with (about 40 % fewer supervoxels than one per
  // occupied cell). The in-cell nearest voxel bounds the search, which is only needed when it
  // lies further from the centre than the cell's faces.
  std::vector<std::int32_t> position;
  std::vector<std::uint8_t> taken(n, 0);
  std::vector<std::uint32_t> unique;
  unique.reserve(cells.size());
  for (auto& [c, pos] : cells) {
    const Eigen::Vector3f centre = origin + (key[pos].cast<float>() + Eigen::Vector3f::Constant(0.5f)) * seed;
    float best = (a.xyz[pos] - centre).squaredNorm();
    if (best > 0.25f * seed * seed) {
      if (position.empty())
        position = positionOfCloudIndex(a, *std::max_element(a.cloud_index.begin(), a.cloud_index.end()) + 1);
      grid.forRadius(centre, std::sqrt(best), [&](int j) {
        const std::uint32_t q = static_cast<std::uint32_t>(position[j]);
        const float d2 = (a.xyz[q] - centre).squaredNorm();
        if (d2 < best || (d2 == best && q < pos)) best = d2, pos = q;
      });
    }
    (void)c;
    if (!taken[pos]) {
      taken[pos] = 1;
      unique.push_back(pos);
    }
  }
  // PCL's density filter: more than 1/20 of the voxels a flat disc of radius seed / 2 would hold.
  const float radius = 0.5f * seed;
  const float min_voxels = 0.05f * radius * radius * 3.14159265f / (edge * edge);
  std::vector<std::uint32_t> seeds;
  seeds.reserve(unique.size());
  for (const std::uint32_t pos : unique) {
    if (min_voxels < 1.f) {  // the seed itself is enough (the defaults: 0.6 voxels)
      seeds.push_back(pos);
      continue;
    }
    int count = 0;
    grid.forRadius(a.xyz[pos], radius, [&](int) { ++count; });
    if (count > min_voxels) seeds.push_back(pos);
  }
  return seeds;
}

}  // namespace

SupervoxelGraph computeSupervoxels(const Cloud& cloud, const SupervoxelSettings& s) {
  SupervoxelGraph out;
  out.voxel_supervoxel.assign(cloud.size(), -1);
  const float edge = std::max(s.voxel_edge, 1e-4f);
  const CellIndex grid(cloud, {}, edge, s.grid_origin);
  if (grid.empty()) return out;
  const VoxelAdjacency a = buildAdjacency(cloud, grid);
  const float seed_res = std::max(s.seed_resolution, edge);
  const std::vector<std::uint32_t> seeds = selectSeeds(a, grid, grid.cell(), seed_res);
  if (seeds.empty()) {
    out.unreached = a.size();
    return out;
  }
  Growth growth(a, s, voxelNormals(a, nullptr));
  // PCL runs int(1.8 seed / voxel) - 1 rounds: far enough for a supervoxel to span its seed cell.
  const int rounds = static_cast<int>(1.8f * seed_res / grid.cell()) - 1;
  growth.seed(seeds, false);
  growth.grow(rounds);
  for (int r = 0; r < s.refine_iterations; ++r) {
    growth.setNormals(voxelNormals(a, &growth.owner()));
    growth.seed(growth.nearestToCentres(), true);
    growth.grow(rounds);
  }

  // Live supervoxels, renumbered densely in id order, with their voxels' means.
  const auto& owner = growth.owner();
  std::vector<int> count(growth.supervoxelCount(), 0);
  for (std::int32_t t : owner)
    if (t >= 0) ++count[t];
  std::vector<std::int32_t> id(count.size(), -1);
  std::int32_t live = 0;
  for (std::size_t t = 0; t < count.size(); ++t)
    if (count[t] > 0) id[t] = live++;
  const std::size_t n = a.size();
  std::vector<std::int32_t> label(n, -1);
  for (std::size_t v = 0; v < n; ++v)
    if (owner[v] >= 0) label[v] = id[owner[v]];
  out.supervoxels = meansOf(a, growth.normals(), label, static_cast<std::size_t>(live));

  // Adjacency: per supervoxel, the higher ids its voxels touch (a stamp per id avoids a set).
  const std::size_t m = out.supervoxels.size();
  std::vector<std::uint32_t> first(m + 1, 0), members(n);
  for (std::size_t v = 0; v < n; ++v)
    if (label[v] >= 0) ++first[label[v] + 1];
  for (std::size_t t = 0; t < m; ++t) first[t + 1] += first[t];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t v = 0; v < n; ++v)
      if (label[v] >= 0) members[fill[label[v]]++] = static_cast<std::uint32_t>(v);
  }
  std::vector<std::uint32_t> stamp(m, UINT32_MAX), touched;
  for (std::uint32_t t = 0; t < m; ++t) {
    touched.clear();
    for (std::uint32_t k = first[t]; k < first[t + 1]; ++k) {
      const std::uint32_t v = members[k];
      for (std::uint32_t e = a.start[v]; e < a.start[v + 1]; ++e) {
        const std::int32_t u = label[a.neighbours[e]];
        if (u > static_cast<std::int32_t>(t) && stamp[u] != t) {
          stamp[u] = t;
          touched.push_back(static_cast<std::uint32_t>(u));
        }
      }
    }
    std::sort(touched.begin(), touched.end());
    for (std::uint32_t u : touched) out.edges.emplace_back(t, u);
  }

  // Unreached specks: the supervoxel of the nearest grown voxel within two voxel edges.
  std::vector<std::int32_t> filled = label;
  std::vector<std::int32_t> position;  // cloud index -> position, for forRadius' answers
  const float reach = 2.f * grid.cell();
  for (std::size_t v = 0; v < n; ++v) {
    if (label[v] >= 0) continue;
    if (position.empty()) position = positionOfCloudIndex(a, cloud.size());
    ++out.unreached;
    float best = INFINITY;
    std::int32_t best_pos = -1;
    grid.forRadius(a.xyz[v], reach, [&](int j) {
      const std::int32_t q = position[j];
      if (label[q] < 0) return;
      const float d = (a.xyz[q] - a.xyz[v]).squaredNorm();
      if (d < best || (d == best && q < best_pos)) best = d, best_pos = q;
    });
    if (best_pos >= 0) filled[v] = label[best_pos];
  }
  for (std::size_t v = 0; v < n; ++v) out.voxel_supervoxel[a.cloud_index[v]] = filled[v];
  return out;
}


namespace {

/// Angle between two vectors (rad); pi / 2 when either vanishes (PCL normalises a zero vector to zero).
float angleBetween(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float la = a.norm(), lb = b.norm();
  if (!(la > 0.f) || !(lb > 0.f)) return 1.5707963f;
  return std::acos(std::clamp(a.dot(b) / (la * lb), -1.f, 1.f));
}

/// Stein et al.'s convexity of the connection between two adjacent supervoxels (symmetric).
bool convexConnection(const Supervoxel& a, const Supervoxel& b, const ConvexitySettings& c) {
  if (c.concavity_tolerance < 0) return false;
  constexpr float kDeg = 57.2957795f;
  const Eigen::Vector3f na = a.normal, nb = b.normal;
  const float normal_angle = angleBetween(na, nb) * kDeg;
  const Eigen::Vector3f b_to_a = a.centroid - b.centroid;
  const Eigen::Vector3f cross = na.cross(nb);
  if (c.smoothness_check) {
    // A step between near-parallel patches: their planes lie further apart than their bend explains.
    const float expected = cross.norm() * c.seed_resolution;
    const float step = std::min(std::abs(b_to_a.dot(na)), std::abs(b_to_a.dot(nb)));
    if (step > expected + c.smoothness_threshold * c.voxel_edge) return false;
  }
  if (c.sanity_check) {
    // Convexity is only defined when the line between the centroids crosses the intersection line
    // of the two planes at a clear angle; the allowance grows with the bend (a sigmoid in degrees).
    const float intersection = angleBetween(cross, b_to_a) * kDeg;
    const float min_angle = std::min(intersection, 180.f - intersection);
    const float threshold = 60.f / (1.f + std::exp(-0.25f * (normal_angle - 25.f)));
    if (min_angle < threshold) return false;
  }
  // Convex when the normals open away from each other along the connection; concave connections
  // pass while they are flatter than the tolerance (sensor noise).
  if (angleBetween(b_to_a, na) - angleBetween(b_to_a, nb) <= 0) return true;
  return normal_angle < c.concavity_tolerance;
}

std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

std::vector<std::uint32_t> convexSegments(const SupervoxelGraph& graph, const ConvexitySettings& c) {
  const std::size_t m = graph.supervoxels.size();
  const std::size_t ne = graph.edges.size();
  std::vector<std::uint8_t> convex(ne), valid(ne);
  const int count = static_cast<int>(ne);
  for (int e = 0; e < count; ++e) {
    const auto& [a, b] = graph.edges[e];
    convex[e] = valid[e] = convexConnection(graph.supervoxels[a], graph.supervoxels[b], c) ? 1 : 0;
  }

  // Neighbour lists (sorted, both directions) with the edge of each entry.
  std::vector<std::uint32_t> first(m + 1, 0);
  for (const auto& [a, b] : graph.edges) ++first[a + 1], ++first[b + 1];
  for (std::size_t t = 0; t < m; ++t) first[t + 1] += first[t];
  std::vector<std::uint32_t> nbr(2 * ne), nbr_edge(2 * ne);
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    // Edges are sorted by (a, b): every list comes out sorted.
    for (std::size_t e = 0; e < ne; ++e) {
      const auto& [a, b] = graph.edges[e];
      nbr[fill[b]] = a, nbr_edge[fill[b]++] = static_cast<std::uint32_t>(e);
    }
    for (std::size_t e = 0; e < ne; ++e) {
      const auto& [a, b] = graph.edges[e];
      nbr[fill[a]] = b, nbr_edge[fill[a]++] = static_cast<std::uint32_t>(e);
    }
  }

  // Extended convexity: a convex connection also needs k common neighbours convexly connected to both.
  if (c.k_factor > 0)
    for (std::size_t e = 0; e < ne; ++e) {
      if (!convex[e]) continue;
      const auto& [a, b] = graph.edges[e];
      int k = 0;
      std::uint32_t i = first[a], j = first[b];
      while (i < first[a + 1] && j < first[b + 1] && k < c.k_factor) {
        if (nbr[i] < nbr[j]) ++i;
        else if (nbr[j] < nbr[i]) ++j;
        else {
          k += convex[nbr_edge[i]] && convex[nbr_edge[j]] ? 1 : 0;
          ++i, ++j;
        }
      }
      if (k < c.k_factor) valid[e] = 0;
    }

  // Region growing over the valid connections.
  std::vector<std::uint32_t> parent(m);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t e = 0; e < ne; ++e)
    if (valid[e]) {
      const std::uint32_t ra = findRoot(parent, graph.edges[e].first), rb = findRoot(parent, graph.edges[e].second);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }

  // Small segments join their largest neighbouring segment (ties: the lower root), pass after
  // pass until none with a neighbour is left; each pass reads every connection once.
  if (c.min_segment_size > 0) {
    std::vector<int> size(m, 0), best_size(m);
    std::vector<std::uint32_t> best(m);
    for (std::uint32_t t = 0; t < m; ++t) ++size[findRoot(parent, t)];
    auto offer = [&](std::uint32_t r, std::uint32_t o) {
      if (size[o] > best_size[r] || (size[o] == best_size[r] && o < best[r])) best[r] = o, best_size[r] = size[o];
    };
    for (bool merged = true; merged;) {
      merged = false;
      std::fill(best_size.begin(), best_size.end(), -1);
      std::iota(best.begin(), best.end(), 0u);
      for (const auto& [a, b] : graph.edges) {
        const std::uint32_t ra = findRoot(parent, a), rb = findRoot(parent, b);
        if (ra == rb) continue;
        offer(ra, rb);
        offer(rb, ra);
      }
      for (std::uint32_t r = 0; r < m; ++r) {
        if (parent[r] != r || size[r] > c.min_segment_size || best_size[r] < 0) continue;
        const std::uint32_t o = findRoot(parent, best[r]);
        if (o == r) continue;
        const std::uint32_t keep = std::min(r, o), gone = std::max(r, o);
        parent[gone] = keep;
        size[keep] += size[gone];
        merged = true;
      }
    }
  }

  std::vector<std::uint32_t> segment(m), dense(m, UINT32_MAX);
  std::uint32_t next = 0;
  for (std::uint32_t t = 0; t < m; ++t) {
    const std::uint32_t r = findRoot(parent, t);
    if (dense[r] == UINT32_MAX) dense[r] = next++;
    segment[t] = dense[r];
  }
  return segment;
}

}  // namespace rasor
