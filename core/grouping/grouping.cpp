#include "core/grouping/grouping.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <tuple>

#include "core/common/math.h"
#include "core/segmentation/container_rims.h"
#include "core/common/timer.h"
#include "core/geometry/circle_fit.h"
#include "core/geometry/clustering.h"
#include "core/geometry/hull.h"
#include "core/geometry/moments.h"
#include "core/geometry/plane.h"

namespace rasor::grouping {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
};

/// Share of a fixture's voxels in front of the wall it sits on.
constexpr double kNearlyAll = 0.9;

/// Up in the scene: the normal of the support plane facing the sensor's up most nearly, when
/// facesSensorUp (furniture_panels.h), else the sensor's up itself.
Eigen::Vector3f sceneUp(const std::vector<Eigen::Vector4f>& planes) {
  const Eigen::Vector4f* best = nullptr;
  for (const Eigen::Vector4f& p : planes)
    if (!best || p[1] < (*best)[1]) best = &p;
  if (best && facesSensorUp(*best)) return best->head<3>();
  return Eigen::Vector3f(0.f, -1.f, 0.f);
}

/// Greedy additive edge contraction (correlation clustering): every pair contributes
/// w (P - stop); the two clusters whose summed contribution is largest are joined, their edges
/// added up, until no pair of clusters has positive evidence. Ties go to the lower ids, so the
/// result does not depend on the heap's internals.
std::vector<int> contract(int patches, const std::vector<PatchPair>& pairs, const std::vector<double>& w,
                          const std::vector<double>& p, double stop) {
  std::vector<std::map<int, double>> adj(patches);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double s = w[k] * (p[k] - stop);
    adj[pairs[k].a][pairs[k].b] += s;
    adj[pairs[k].b][pairs[k].a] += s;
  }
  using Item = std::tuple<double, int, int, int, int>;  // score, -a, -b, version a, version b
  std::priority_queue<Item> heap;
  std::vector<int> version(patches, 0);
  for (int a = 0; a < patches; ++a)
    for (const auto& [b, s] : adj[a])
      if (a < b && s > 0) heap.emplace(s, -a, -b, 0, 0);
  UnionFind uf(patches);
  while (!heap.empty()) {
    const auto [s, na, nb, va, vb] = heap.top();
    heap.pop();
    const int a = -na, b = -nb;
    if (version[a] != va || version[b] != vb || uf.parent[a] != a || uf.parent[b] != b) continue;
    // Join b into a (a < b keeps the lower id as root).
    uf.parent[b] = a;
    ++version[a];
    ++version[b];
    for (const auto& [c, sc] : adj[b]) {
      if (c == a) continue;
      adj[a][c] += sc;
      adj[c].erase(b);
      adj[c][a] = adj[a][c];
    }
    adj[a].erase(b);
    adj[b].clear();
    for (const auto& [c, sc] : adj[a])
      if (sc > 0) {
        const int lo = std::min(a, c), hi = std::max(a, c);
        heap.emplace(sc, -lo, -hi, version[lo], version[hi]);
      }
  }
  std::vector<int> root(patches);
  for (int i = 0; i < patches; ++i) root[i] = uf.find(i);
  return root;
}


/// Footprint of a set of voxels on the dominant support: 2-D coordinates in the support plane,
/// heights above it, and how vertical the surface is.
struct Footprint {
  std::vector<Eigen::Vector2d> xy;
  double hmin = INFINITY, hmax = -INFINITY;
  double up_cos = 0;  ///< mean |voxel normal . up| (0: vertical walls)
};

struct Circle {
  Eigen::Vector2d centre{0, 0};
  double radius = 0, rms = INFINITY;
  bool valid() const { return std::isfinite(rms); }
};

/// Kasa least-squares circle through 2-D points; rms = RMS radial residual (m).
Circle fitCircle(const std::vector<const std::vector<Eigen::Vector2d>*>& parts) {
  Circle c;
  Eigen::Vector2d mean(0, 0);
  std::size_t n = 0;
  for (const auto* p : parts)
    for (const auto& q : *p) mean += q, ++n;
  if (n < 10) return c;
  mean /= double(n);
  KasaCircleFit fit;
  for (const auto* p : parts)
    for (const auto& q : *p) {
      const Eigen::Vector2d d = q - mean;
      fit.add(d.x(), d.y());
    }
  Eigen::Vector2d centre;
  double r2 = 0;
  if (!fit.solve(centre, r2)) return c;
  c.centre = mean + centre;
  c.radius = std::sqrt(r2);
  double e = 0;
  for (const auto* p : parts)
    for (const auto& q : *p) {
      const double d = (q - c.centre).norm() - c.radius;
      e += d * d;
    }
  c.rms = std::sqrt(e / double(n));
  return c;
}


/// RMS distance of 2-D points to their least-squares line (m).
double lineRms(const std::vector<const std::vector<Eigen::Vector2d>*>& parts) {
  Eigen::Vector2d mean(0, 0);
  std::size_t n = 0;
  for (const auto* p : parts)
    for (const auto& q : *p) mean += q, ++n;
  if (n < 2) return 0;
  mean /= double(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto* p : parts)
    for (const auto& q : *p) cov.noalias() += (q - mean) * (q - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(cov / double(n));
  return std::sqrt(std::max(0.0, es.eigenvalues()(0)));
}

}  // namespace

const ParameterBinding<GroupingParams>& groupingBinding() {
  using G = GroupingParams;
  static const auto binding = [] {
    ParameterBinding<G> b;
    b.number(&G::stop_probability, "stop_probability", "Stopping probability", "", 0.01, 0.99, 0.01, 0.5,
             "Patches are joined while the contact-weighted evidence P(same) - this is positive between two groups.")
        .number(&G::resplit_stop, "resplit_stop", "Oversized-group stop", "", 0, 0.99, 0.01, 0.75,
                "A group larger or longer than any object (the object limits) is cut again, joining only patches with P(same) above this (odds 3 : 1 instead of 1 : 1), and its pieces are judged again; at or below the stopping probability it is off.")
        .number(&G::min_object_size, "min_object_size", "Minimum object size", "voxels", 1, 100000, 1, 40,
                "Smaller groups join the neighbouring object with the most evidence, or are dropped.");
    bindObjectLimits(b, &G::limits)
        .number(&G::support_fraction, "support_fraction", "Support fragment fraction", "", 0, 1, 0.05, 0.7,
                "Groups with at least this fraction of voxels within the margin of a support plane are support.")
        .number(&G::cylinder_rms, "cylinder_rms", "Round wall fit", "m", 0, 0.05, 0.001, 0.006,
                "Two touching groups of upright walls whose footprints on the support lie on one circle within this RMS are one round object (the inside and outside of a cup, a can's halves around an occluder); 0 turns it off.")
        .number(&G::cylinder_up_cos, "cylinder_up_cos", "Round wall verticality", "", 0, 1, 0.05, 0.5,
                "A group counts as an upright wall when its mean |normal . up| is at most this.")
        .number(&G::cylinder_max_radius, "cylinder_max_radius", "Round wall radius", "m", 0.02, 1, 0.01, 0.2,
                "Largest footprint circle radius of a round object.")
        .number(&G::cylinder_overlap, "cylinder_overlap", "Round wall height overlap", "", 0, 1, 0.05, 0.5,
                "The two walls' height ranges overlap by at least this fraction of the shorter one (a can standing on a can stays two).")
        .number(&G::cylinder_floor, "cylinder_floor", "Container floor", "", 0, 1, 0.05, 0.7,
                "A flat group at support height with this fraction of its footprint inside a touching round object's circle is that container's floor.")
        .number(&G::fixture_depth, "fixture_depth", "Fixture depth", "m", 0, 0.2, 0.005, 0.04,
                "A candidate with 90 % of its voxels at most this far in front of a support standing perpendicular on the floor (a cabinet front, a wall) is a fixture on it, a handle or a switch, not an object; 0 turns it off.")
        .number(&G::nested_support_min_size, "nested_support_min_size", "Inner support size", "voxels", 0, 1000000, 50, 400,
                "A group larger than any object, even when cut again, whose up-facing patches at one height hold at least this many voxels stands on them: they become support and the rest is grouped again (the floor of a box or drawer, a couch seat); 0 turns it off.")
        .number(&G::support_band, "support_band", "Support band", "RMS", 0, 5, 0.25, 2,
                "Points of an object within this many RMS of a support's own points from its plane are the support's (the voxels at an object's foot hold both); objects reaching below the band keep all their points; 0 turns it off.")
        .number(&G::bump_angle, "support_bump_angle", "Support bump angle", "deg", 0, 45, 0.5, 10,
                "A candidate whose voxels next to a support meet it with normals within this mean angle continues the support without a crease (a cushion's dome, a fold of cloth) and is background; whatever rests on a surface meets it at a crease; 0 turns it off.");
    bindPanelRule(b, &G::panels);
    return b;
  }();
  return binding;
}

const ParameterSchema& groupingSchema() {
  static const ParameterSchema schema = groupingBinding().schema(patchBinding().schema(preprocessBinding().schema()));
  return schema;
}

Evidence evidence(const Scan& scan, const Model& model, const ParameterSet* params) {
  const ParameterSet defaults("grouping", groupingSchema());
  Evidence e;
  e.graph = buildPatchGraph(scan, patchParams(params ? *params : defaults));
  e.probability = model.probabilities(e.graph.features);
  return e;
}

bool defaultPatchGraph(const ParameterSet& params) {
  static const ParameterSet defaults("grouping", groupingSchema());  // asked once per auto run
  for (const auto& specs : {patchSpecs(), preprocessSpecs()})
    for (const ParameterSpec& spec : specs)
      if (!(params.value(spec.key) == defaults.value(spec.key))) return false;
  return true;
}

namespace {

/// The support's own band: a table's points spread about its plane by the sensor's noise, and
/// the voxels at an object's foot hold both, so the table's points within `band` RMS of the
/// support's points (per plane and scan; 2: about 95 % of them) come out of the objects standing
/// on it. An object that reaches below the band (on a lower shelf, across the plane's extension)
/// or lies mostly within it keeps all its points, and a container keeps its floor (`floor_voxel`).
void trimSupportBand(const Cloud& in, const PatchGraph& g, double band, const std::vector<char>& floor_voxel,
                     Segmentation& result) {
  if (band <= 0) return;
  Segment trimmed;
  trimmed.kind = SegmentKind::Support;
  // Each support's RMS over every fourth input point: tens of thousands of a table's points
  // are plenty for a spread.
  const std::size_t planes = g.support_planes.size();
  std::vector<std::int8_t> support_of(g.pre.voxel_size.size(), -1);
  for (std::size_t k = 0; k < planes && k < 127; ++k)
    for (int v : g.support_voxels[k]) support_of[v] = static_cast<std::int8_t>(k);
  std::vector<double> ss(planes, 0.0);
  std::vector<std::size_t> count(planes, 0);
  for (std::size_t i = 0; i < g.pre.point_to_voxel.size(); i += 4) {
    const int v = g.pre.point_to_voxel[i];
    const int k = v >= 0 ? support_of[v] : -1;
    if (k < 0) continue;
    const Eigen::Vector4f& pl = g.support_planes[k];
    const double h = pl.head<3>().dot(in.points[i].getVector3fMap()) + pl[3];
    ss[k] += h * h;
    ++count[k];
  }
  for (std::size_t k = 0; k < planes; ++k) {
    if (count[k] == 0) continue;
    const Eigen::Vector4f& pl = g.support_planes[k];
    auto height = [&](int i) { return pl.head<3>().dot(in.points[i].getVector3fMap()) + pl[3]; };
    const float skin = static_cast<float>(band * std::sqrt(ss[k] / count[k]));
    std::vector<float> h;
    for (Segment& seg : result.segments) {
      if (!seg.isObject()) continue;
      h.resize(seg.indices.size());
      std::size_t below = 0, in_band = 0;
      for (std::size_t j = 0; j < h.size(); ++j) {
        h[j] = height(seg.indices[j]);
        below += h[j] < -skin;
        in_band += std::abs(h[j]) <= skin;
      }
      // Reaching below the band, or lying flat within it (a sheet of paper): not standing on it.
      if (below > 0.02 * seg.indices.size() || 2 * in_band > seg.indices.size() || in_band == 0) continue;
      std::size_t kept = 0;
      for (std::size_t j = 0; j < h.size(); ++j) {
        const int v = g.pre.point_to_voxel[seg.indices[j]];
        if (std::abs(h[j]) <= skin && !(v >= 0 && floor_voxel[v]))
          trimmed.indices.push_back(seg.indices[j]);
        else
          seg.indices[kept++] = seg.indices[j];
      }
      seg.indices.resize(kept);
    }
  }
  if (!trimmed.indices.empty()) result.segments.push_back(std::move(trimmed));
}

/// Voxel pairs across a candidate's boundary with the supports that supportBumpsToBackground
/// needs before it judges: a few pairs at a corner say nothing about a crease.
constexpr int kBumpPairs = 20;

/// Support bumps: whatever rests on a surface meets it at a crease, where the normal turns (at
/// the 1 cm grid by 28 deg or more on every mOSD learn object, against 5-9 deg for a couch
/// cushion's domes). An object candidate whose voxel pairs with the supports' voxels (within
/// `adjacency`, at least kBumpPairs) have normals within `angle_deg` on average continues a
/// support smoothly and is background. Returns how many became background.
int supportBumpsToBackground(const PatchGraph& g, float adjacency, double angle_deg, VoxelSegments& kept) {
  if (angle_deg <= 0) return 0;
  const Cloud& cloud = *g.pre.cloud;
  std::vector<int> support;
  for (const auto& s : kept)
    if (s.kind == SegmentKind::Support) support.insert(support.end(), s.voxels.begin(), s.voxels.end());
  if (support.empty()) return 0;
  const RadiusGrid grid(cloud, support, adjacency);
  const double min_cos = std::cos(angle_deg * kDegToRad);
  int bumps = 0;
  for (auto& s : kept) {
    if (s.kind != SegmentKind::Object) continue;
    double sum = 0;
    int pairs = 0;
    for (int v : s.voxels) {
      const Eigen::Vector3f& nv = g.normals[v];
      if (!std::isfinite(nv.x())) continue;
      grid.forNeighbours(v, [&](int j) {
        const Eigen::Vector3f& nj = g.normals[j];
        if (!std::isfinite(nj.x())) return;
        sum += std::abs(nv.dot(nj));
        ++pairs;
      });
    }
    if (pairs >= kBumpPairs && sum / pairs >= min_cos) {
      s.kind = SegmentKind::Background;
      ++bumps;
    }
  }
  return bumps;
}

}  // namespace

Segmentation segment(const Scan& scan, const ParameterSet& params, const Model& model, ProgressSink* progress,
                     Evidence* evidence) {
  Segmentation result;
  result.width = scan.cloud->width;
  result.height = scan.cloud->height;
  checkCancel(progress);
  Stopwatch total;
  const PatchParams pp = patchParams(params);
  const GroupingParams gp = groupingBinding().read(params);
  PatchGraph g = buildPatchGraph(scan, pp, &result);
  checkCancel(progress);
  Stopwatch sw;
  const Cloud& cloud = *g.pre.cloud;
  const int m = static_cast<int>(g.patches.size());
  std::vector<double> prob = model.probabilities(g.features);
  result.addTiming("classify", sw.lap());

  const std::vector<int> root = contract(m, g.pairs, g.weights, prob, gp.stop_probability);
  // Groups of patches, numbered by their root patch.
  std::vector<int> group_of(m, -1), group_size;
  int groups = 0;
  for (int p = 0; p < m; ++p) {
    if (group_of[root[p]] < 0) {
      group_of[root[p]] = groups++;
      group_size.push_back(0);
    }
    group_of[p] = group_of[root[p]];
    group_size[group_of[p]] += g.patches[p].size;
  }
  // Small groups join the neighbouring large group with the most evidence (sum of w P), else drop.
  const int min_object = gp.min_object_size;
  std::vector<int> final_group(groups);
  std::iota(final_group.begin(), final_group.end(), 0);
  {
    std::vector<std::map<int, double>> pull(groups);
    for (std::size_t k = 0; k < g.pairs.size(); ++k) {
      const int ga = group_of[g.pairs[k].a], gb = group_of[g.pairs[k].b];
      if (ga == gb || g.pairs[k].contact == 0) continue;
      if (group_size[ga] < min_object && group_size[gb] >= min_object) pull[ga][gb] += g.weights[k] * prob[k];
      if (group_size[gb] < min_object && group_size[ga] >= min_object) pull[gb][ga] += g.weights[k] * prob[k];
    }
    for (int q = 0; q < groups; ++q) {
      if (group_size[q] >= min_object) continue;
      int best = -1;
      double bw = 0;
      for (const auto& [t, v] : pull[q])
        if (v > bw) {
          bw = v;
          best = t;
        }
      final_group[q] = best;  // -1: dropped
    }
  }
  std::vector<std::vector<int>> sets(groups);
  std::vector<char> round_object(groups, 0);  // round groups that took in others: never support
  // Voxels of container floors joined to their walls: a pot's floor lies as low as the table
  // and would otherwise go back to it with the support's band.
  std::vector<char> floor_voxel(cloud.size(), 0);
  for (int p = 0; p < m; ++p) {
    const int t = final_group[group_of[p]];
    if (t >= 0) sets[t].insert(sets[t].end(), g.patch_voxels[p].begin(), g.patch_voxels[p].end());
  }
  const int max_object = gp.limits.max_size;
  const double support_fraction = gp.support_fraction;
  const float margin = pp.support_margin;
  auto onSupport = [&](const std::vector<int>& set, const std::vector<Eigen::Vector4f>& planes) {
    int on = 0;
    for (int i : set) {
      const auto& q = cloud.points[i];
      for (const auto& pl : planes)
        if (std::abs(pl[0] * q.x + pl[1] * q.y + pl[2] * q.z + pl[3]) <= margin) {
          ++on;
          break;
        }
    }
    return on;
  };
  if (g.has_support && gp.cylinder_rms > 0) {
    // Upright round objects (cups, pots, cans) come apart where the classifier has no evidence:
    // the inside of a container against its outside, the halves of a can on either side of an
    // occluder, a container's floor (flat, at table height, concave to its walls, like a piece of
    // table). Their footprints on the support lie on one circle, which flat objects' do not.
    const int G = groups;
    std::vector<Footprint> fp(G);
    const Eigen::Vector3f up = g.up.normalized();
    const Eigen::Vector3f ax = up.unitOrthogonal(), ay = up.cross(ax);
    std::vector<char> support_like(G, 0);
    for (int q = 0; q < G; ++q) {
      if (sets[q].empty()) continue;
      Footprint& f = fp[q];
      int with_normal = 0;
      for (int i : sets[q]) {
        const Eigen::Vector3f x = cloud.points[i].getVector3fMap();
        f.xy.emplace_back(x.dot(ax), x.dot(ay));
        const double h = up.dot(x) + g.support_d;
        f.hmin = std::min(f.hmin, h);
        f.hmax = std::max(f.hmax, h);
        const Eigen::Vector3f& nv = g.normals[i];
        if (std::isfinite(nv.x())) {
          f.up_cos += std::abs(nv.dot(up));
          ++with_normal;
        }
      }
      f.up_cos = with_normal ? f.up_cos / with_normal : 1;
      support_like[q] = onSupport(sets[q], g.support_planes) >= support_fraction * double(sets[q].size());
    }
    std::set<std::pair<int, int>> touching;
    for (std::size_t k = 0; k < g.pairs.size(); ++k) {
      const int ga = final_group[group_of[g.pairs[k].a]], gb = final_group[group_of[g.pairs[k].b]];
      if (ga < 0 || gb < 0 || ga == gb) continue;
      touching.emplace(std::min(ga, gb), std::max(ga, gb));
    }
    UnionFind merged(G);
    auto wall = [&](int q) {
      const int n = static_cast<int>(sets[q].size());
      return !support_like[q] && n >= min_object && n <= max_object && fp[q].up_cos <= gp.cylinder_up_cos;
    };
    // RMS of a container's wall footprints about their circle, as a fraction of its radius, up to
    // which they surround a floor (a bowl's walls slope from its foot to its rim).
    constexpr double kFloorRing = 0.25;
    auto roundWithin = [&](const Circle& c, double rms) {
      return c.valid() && c.radius >= 0.015 && c.radius <= gp.cylinder_max_radius && c.rms <= rms;
    };
    auto roundEnough = [&](const Circle& c) { return roundWithin(c, gp.cylinder_rms); };
    // The wall footprints of everything joined to root r so far, and their height range.
    auto walls = [&](int r, double& hmin, double& hmax) {
      std::vector<const std::vector<Eigen::Vector2d>*> parts;
      hmin = INFINITY;
      hmax = -INFINITY;
      for (int q = 0; q < G; ++q)
        if (merged.find(q) == r && wall(q)) {
          parts.push_back(&fp[q].xy);
          hmin = std::min(hmin, fp[q].hmin);
          hmax = std::max(hmax, fp[q].hmax);
        }
      return parts;
    };
    auto partsRms = [&](const Circle& c, const std::vector<const std::vector<Eigen::Vector2d>*>& parts) {
      double e = 0;
      std::size_t n = 0;
      for (const auto* p : parts)
        for (const auto& q : *p) {
          const double d = (q - c.centre).norm() - c.radius;
          e += d * d;
          ++n;
        }
      return n ? std::sqrt(e / double(n)) : INFINITY;
    };
    // Walls need not touch: the inside and the outside of a cup meet only at its rim, which the
    // voxel grid rarely resolves. Pairs of walls are candidates whatever their distance; the
    // circle decides.
    std::vector<Eigen::Vector2d> centre(G, Eigen::Vector2d::Zero());
    for (int q = 0; q < G; ++q) {
      for (const auto& x : fp[q].xy) centre[q] += x;
      if (!fp[q].xy.empty()) centre[q] /= double(fp[q].xy.size());
    }
    for (int a = 0; a < G; ++a)
      for (int b = a + 1; b < G; ++b)
        if (wall(a) && wall(b) && (centre[a] - centre[b]).norm() <= 2 * gp.cylinder_max_radius) touching.emplace(a, b);
    // Each root's generation changes when it takes in a group, so a pair is fitted again only
    // when one side has grown.
    std::vector<int> generation(G, 0);
    std::set<std::tuple<int, int, int, int>> tried;
    bool changed = true;
    for (int round = 0; changed && round < 6; ++round) {
      changed = false;
      for (const auto& [a, b] : touching) {
        const int ra = merged.find(a), rb = merged.find(b);
        if (ra == rb || !tried.emplace(ra, rb, generation[ra], generation[rb]).second) continue;
        double ha0, ha1, hb0, hb1;
        const auto pa = walls(ra, ha0, ha1), pb = walls(rb, hb0, hb1);
        // A flat group at support height inside the circle of a round group it touches is its
        // floor.
        for (int flip = 0; flip < 2; ++flip) {
          const int f = flip ? rb : ra, w = flip ? ra : rb;
          const auto& pw = flip ? pa : pb;
          if (!support_like[f] || merged.find(f) != f || pw.empty()) continue;
          bool alone = true;
          for (int q = 0; q < G; ++q) alone = alone && (q == f || merged.find(q) != f);
          if (!alone) continue;
          const Circle c = fitCircle(pw);
          int inside = 0;
          for (const auto& q : fp[f].xy) inside += (q - c.centre).norm() < c.radius;
          // A bowl's walls slope, so their footprint is a ring rather than a circle: the floor
          // needs them around it, not on one thin circle.
          if (!roundWithin(c, std::max(gp.cylinder_rms, kFloorRing * c.radius)) || inside < gp.cylinder_floor * double(fp[f].xy.size())) continue;
          merged.parent[f] = w;
          for (int i : sets[f]) floor_voxel[i] = 1;
          support_like[f] = 0;
          ++generation[w];
          changed = true;
          break;
        }
        if (merged.find(ra) == merged.find(rb)) continue;
        // Walls on one circle whose height ranges overlap (so a can on a can stays two).
        if (pa.empty() || pb.empty()) continue;
        const double overlap = std::min(ha1, hb1) - std::max(ha0, hb0);
        if (overlap < gp.cylinder_overlap * std::min(ha1 - ha0, hb1 - hb0)) continue;
        auto parts = pa;
        parts.insert(parts.end(), pb.begin(), pb.end());
        const Circle c = fitCircle(parts);
        const double line = lineRms(parts);
        // Two flat faces in a row fit a wide circle as well as a line: round means far better
        // than a line.
        if (!roundEnough(c) || line < 3 * c.rms || partsRms(c, pa) > gp.cylinder_rms || partsRms(c, pb) > gp.cylinder_rms) continue;
        merged.parent[std::max(ra, rb)] = std::min(ra, rb);
        ++generation[std::min(ra, rb)];
        changed = true;
      }
    }
    // Cylinders lying on their side, cut by an occluder in front: two object groups whose voxel
    // normals are all perpendicular to one (not upright) axis, spread around it, and whose points
    // lie on one circle across it. No contact needed: the occluder usually touches both parts.
    for (int a = 0; a < G; ++a)
      for (int b = a + 1; b < G; ++b) {
        if (merged.find(a) == merged.find(b) || support_like[a] || support_like[b]) continue;
        const int na = static_cast<int>(sets[a].size()), nb = static_cast<int>(sets[b].size());
        if (na < min_object || nb < min_object || na > max_object || nb > max_object) continue;
        if ((centre[a] - centre[b]).norm() > 2 * gp.cylinder_max_radius) continue;
        Eigen::Matrix3d nn = Eigen::Matrix3d::Zero();
        int with_normal = 0;
        for (int q : {a, b})
          for (int i : sets[q]) {
            const Eigen::Vector3d nv = g.normals[i].cast<double>();
            if (!std::isfinite(nv.x())) continue;
            nn.noalias() += nv * nv.transpose();
            ++with_normal;
          }
        if (with_normal < 30) continue;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(nn / double(with_normal));
        const Eigen::Vector3d axis = es.eigenvectors().col(0);
        // Normals along the axis (caps, flat faces) or all parallel (one flat face): no cylinder.
        if (es.eigenvalues()(0) > 0.05 || es.eigenvalues()(1) < 0.05) continue;
        if (std::abs(axis.dot(up.cast<double>())) > 0.7) continue;  // upright: the wall rule's case
        const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
        std::vector<Eigen::Vector2d> pa, pb;
        for (int i : sets[a]) pa.emplace_back(cloud.points[i].getVector3fMap().cast<double>().dot(u), cloud.points[i].getVector3fMap().cast<double>().dot(v));
        for (int i : sets[b]) pb.emplace_back(cloud.points[i].getVector3fMap().cast<double>().dot(u), cloud.points[i].getVector3fMap().cast<double>().dot(v));
        const std::vector<const std::vector<Eigen::Vector2d>*> both{&pa, &pb};
        const Circle c = fitCircle(both);
        // A lying can shows less of its circle than a standing one's walls: twice a line suffices.
        if (!roundEnough(c) || lineRms(both) < 2 * c.rms || partsRms(c, {&pa}) > gp.cylinder_rms ||
            partsRms(c, {&pb}) > gp.cylinder_rms)
          continue;
        const int ra = merged.find(a), rb = merged.find(b);
        merged.parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    for (int q = 0; q < G; ++q) {
      const int r = merged.find(q);
      if (r != q && !sets[q].empty()) {
        sets[r].insert(sets[r].end(), sets[q].begin(), sets[q].end());
        sets[q].clear();
        round_object[r] = true;
      }
    }
  }
  VoxelSegments kept;
  for (std::size_t s = 0; s < g.support_voxels.size(); ++s) {
    kept.push_back({g.support_voxels[s], SegmentKind::Support});
    PlaneDiagnostic d;
    d.coefficients = g.support_planes[s];
    d.inliers = static_cast<int>(g.support_voxels[s].size());
    d.height = -g.support_planes[s][3];
    result.diagnostics.planes.push_back(d);
  }
  int objects = 0, panels = 0, recut = 0, nested = 0;
  // A handle, knob or switch on a cabinet front or a wall: nearly all of it within fixture_depth
  // in front of a support plane that stands upright (perpendicular to sceneUp). Objects stand
  // on floors and reach further out of any wall behind them.
  auto isFixture = [&](const std::vector<int>& set, const std::vector<Eigen::Vector4f>& planes) {
    if (planes.empty() || gp.fixture_depth <= 0) return false;
    const Eigen::Vector3f up = sceneUp(planes);
    for (const Eigen::Vector4f& w : planes) {
      if (std::abs(w.head<3>().dot(up)) > kPanelPerpendicular) continue;
      std::size_t in = 0;
      for (int i : set) {
        const float d = w.head<3>().dot(cloud.points[i].getVector3fMap()) + w[3];
        in += d >= -margin && d <= gp.fixture_depth;
      }
      if (double(in) >= kNearlyAll * double(set.size())) return true;
    }
    return false;
  };
  int fixtures = 0, carriers = 0;
  UnderSupport underSupport(cloud, g.support_voxels, g.support_planes, pp.pre.leaf);
  // `oversized` (when given) tells that the object limits made the group background; `planes`
  // are the supports it is judged against (the scan's, and a floor found inside a group).
  auto classify = [&](const std::vector<int>& set, bool round, bool* oversized,
                      const std::vector<Eigen::Vector4f>& planes) {
    const int on = round ? 0 : onSupport(set, planes);
    if (!planes.empty() && on >= support_fraction * double(set.size())) return SegmentKind::Support;
    if (static_cast<int>(set.size()) < min_object) return SegmentKind::Background;
    if (exceedsObjectLimits(cloud, set, gp.limits)) {
      if (oversized) *oversized = true;
      return SegmentKind::Background;
    }
    if (isFurniturePanel(cloud, set, planes, gp.panels)) {
      ++panels;
      return SegmentKind::Background;
    }
    if (isFixture(set, planes)) {
      ++fixtures;
      return SegmentKind::Background;
    }
    if (gp.panels.under_support && underSupport(set)) {
      ++carriers;
      return SegmentKind::Background;
    }
    return SegmentKind::Object;
  };
  // A group larger than any object: some of its joins were wrong (an object standing on a couch
  // seat, in a box, on a shelf board's edge). Its patches are contracted again, joining only on
  // stronger evidence; the pieces by root patch (-1: voxels of no patch).
  // `without`: patches left out of the contraction (their voxels come back under root -1).
  auto cutAgain = [&](const std::vector<int>& set, const std::vector<char>* without, double stop) {
    std::vector<char> in(m, 0);
    for (int i : set)
      if (g.voxel_patch[i] >= 0) in[g.voxel_patch[i]] = 1;
    if (without)
      for (int p = 0; p < m; ++p) in[p] = in[p] && !(*without)[p];
    std::vector<PatchPair> sub;
    std::vector<double> sub_w, sub_p;
    for (std::size_t k = 0; k < g.pairs.size(); ++k)
      if (in[g.pairs[k].a] && in[g.pairs[k].b]) {
        sub.push_back(g.pairs[k]);
        sub_w.push_back(g.weights[k]);
        sub_p.push_back(prob[k]);
      }
    const std::vector<int> r = contract(m, sub, sub_w, sub_p, stop);
    std::map<int, std::vector<int>> pieces;
    for (int i : set) {
      const int p = g.voxel_patch[i];
      pieces[p >= 0 && in[p] ? r[p] : -1].push_back(i);
    }
    return pieces;
  };
  // A piece still larger than any object may stand on a surface no support search found, being
  // smaller than a table (the floor of a box or a drawer, a couch seat, a shelf board): the
  // largest set of up-facing patches at one height. The model never saw such a surface next to
  // an object (supports are removed before training), so its P(same) there means nothing.
  const float cos_up = std::cos(pp.support_angle * kDegToRadF);
  constexpr float kHiddenFloor = 0.2f;  // m: how far a nested floor's hull reaches under what hides it
  auto nestedSupport = [&](const std::vector<int>& set) {
    std::vector<int> flat;
    const Eigen::Vector3f up = sceneUp(g.support_planes);
    for (int i : set) {
      const int p = g.voxel_patch[i];
      if (p >= 0 && std::abs(g.patches[p].normal.dot(up)) >= cos_up) flat.push_back(p);
    }
    std::sort(flat.begin(), flat.end());
    flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    std::vector<char> best(m, 0);
    int best_size = 0;
    for (int s : flat) {
      const Patch& ps = g.patches[s];
      int size = 0;
      for (int p : flat)
        if (std::abs(ps.normal.dot(g.patches[p].centroid - ps.centroid)) <= margin) size += g.patches[p].size;
      if (size <= best_size) continue;
      best_size = size;
      for (int p : flat) best[p] = std::abs(ps.normal.dot(g.patches[p].centroid - ps.centroid)) <= margin;
    }
    if (gp.nested_support_min_size <= 0 || best_size < gp.nested_support_min_size) best.assign(m, 0);
    return best;
  };
  auto keep = [&](std::vector<int>&& set, SegmentKind kind) {
    objects += kind == SegmentKind::Object;
    kept.push_back({std::move(set), kind});
  };
  // A flat piece whose plane runs on through the rest of the oversized group it was cut from
  // is a piece of a wall (occluders cut a box's back wall into pieces shorter than a panel): the
  // panel rule judges it together with the rest of its plane in `group` (voxels of patches
  // marked in `without` left out).
  auto partOfWall = [&](const std::vector<int>& part, const std::vector<int>& group, const std::vector<char>* without,
                        const std::vector<Eigen::Vector4f>& planes) {
    Eigen::Vector4f wall;
    if (!panelPlane(cloud, part, gp.panels.inliers, wall)) return false;
    std::vector<int> joint = part;
    for (int i : group) {
      const int p = g.voxel_patch[i];
      if ((p < 0 || !without || !(*without)[p]) &&
          std::abs(wall.head<3>().dot(cloud.points[i].getVector3fMap()) + wall[3]) <= kPanelBand)
        joint.push_back(i);
    }
    std::sort(joint.begin(), joint.end());
    joint.erase(std::unique(joint.begin(), joint.end()), joint.end());
    const bool panel = isFurniturePanel(cloud, joint, planes, gp.panels);
    panels += panel;
    return panel;
  };
  // Keeps the parts cut from one oversized group. Its flat background parts standing upright on
  // the floor (a container's walls, a drawer's front) join the planes a fixture sits on, so a
  // handle cut off a drawer front is a fixture too.
  auto keepWithFixtures = [&](std::vector<std::pair<std::vector<int>, SegmentKind>>& parts,
                              const std::vector<Eigen::Vector4f>& planes) {
    std::vector<Eigen::Vector4f> walls = planes;
    Eigen::Vector4f w;
    const Eigen::Vector3f up = sceneUp(planes);
    for (const auto& [part, kind] : parts)
      if (kind == SegmentKind::Background && static_cast<int>(part.size()) >= min_object &&
          panelPlane(cloud, part, gp.panels.inliers, w) && std::abs(w.head<3>().dot(up)) <= kPanelPerpendicular)
        walls.push_back(w[3] < 0 ? Eigen::Vector4f(-w) : w);
    for (auto& [part, kind] : parts) {
      if (kind == SegmentKind::Object && walls.size() > planes.size() && isFixture(part, walls)) {
        ++fixtures;
        kind = SegmentKind::Background;
      }
      keep(std::move(part), kind);
    }
  };
  // Splits an oversized piece standing on a nested floor: the floor becomes support, the rest is
  // contracted again and judged; false when the piece holds no such floor.
  auto splitOnFloor = [&](std::vector<int>& set) {
    const std::vector<char> floor = nestedSupport(set);
    if (std::find(floor.begin(), floor.end(), 1) == floor.end()) return false;
    ++nested;
    std::vector<int> flat;
    for (int i : set)
      if (g.voxel_patch[i] >= 0 && floor[g.voxel_patch[i]]) flat.push_back(i);
    Eigen::Vector4f plane = fitPlaneLeastSquares(cloud, flat);
    if (plane[3] < 0) plane = -plane;  // normal towards the sensor, as the supports'
    std::vector<Eigen::Vector4f> planes = g.support_planes;
    planes.push_back(plane);
    PlaneDiagnostic d;
    d.coefficients = plane;
    d.inliers = static_cast<int>(flat.size());
    d.height = -plane[3];
    result.diagnostics.planes.push_back(d);
    // What stands on the floor lies over it, as in a prism over its hull; what runs along its
    // edge belongs to its container (a drawer's handle, a couch's back). The hull reaches under
    // what stands on the floor where nothing is seen below it (a wall in front hides the floor
    // before an object), as sci's does. A point is over the floor when the hull holds it two
    // cells away in all four directions.
    const PlaneFrame frame(plane);
    std::vector<Eigen::Vector2f> uv, above, below;
    uv.reserve(flat.size());
    for (int i : flat) uv.push_back(frame.project(cloud.points[i].getVector3fMap()));
    for (int i : set)
      if (frame.height(cloud.points[i].getVector3fMap()) > margin) above.push_back(frame.project(cloud.points[i].getVector3fMap()));
    for (const auto& q : cloud.points)
      if (frame.height(q.getVector3fMap()) < -margin) below.push_back(frame.project(q.getVector3fMap()));
    HullOptions ho;
    ho.resolution = std::max(pp.pre.leaf, 0.005f);  // unvoxelised scans: 5 mm cells
    ho.extension = kHiddenFloor;
    const GridHull hull(uv, above, below, ho);
    const float e = 2 * ho.resolution;
    auto standsOn = [&](const std::vector<int>& part) {
      std::size_t over = 0;
      for (int i : part) {
        const Eigen::Vector2f q = frame.project(cloud.points[i].getVector3fMap());
        over += hull.contains(q + Eigen::Vector2f(e, 0)) && hull.contains(q - Eigen::Vector2f(e, 0)) &&
                hull.contains(q + Eigen::Vector2f(0, e)) && hull.contains(q - Eigen::Vector2f(0, e));
      }
      return 2 * over >= part.size();
    };
    auto rest = cutAgain(set, &floor, gp.resplit_stop);
    keep(std::move(flat), SegmentKind::Support);
    std::vector<std::pair<std::vector<int>, SegmentKind>> parts;
    for (auto& [r, part] : rest) {
      if (r < 0)
        part.erase(std::remove_if(part.begin(), part.end(),
                                  [&](int i) { return g.voxel_patch[i] >= 0 && floor[g.voxel_patch[i]]; }),
                   part.end());
      if (part.empty()) continue;
      const SegmentKind kr = r < 0 || !standsOn(part) || partOfWall(part, set, &floor, planes)
                                 ? SegmentKind::Background
                                 : classify(part, false, nullptr, planes);
      parts.emplace_back(std::move(part), kr);
    }
    keepWithFixtures(parts, planes);
    return true;
  };
  for (auto& set : sets) {
    if (set.empty()) continue;
    std::sort(set.begin(), set.end());
    bool oversized = false;
    const SegmentKind kind = classify(set, round_object[&set - sets.data()], &oversized, g.support_planes);
    if (!oversized || gp.resplit_stop <= gp.stop_probability) {
      keep(std::move(set), kind);
      continue;
    }
    auto pieces = cutAgain(set, nullptr, gp.resplit_stop);
    if (pieces.size() == 1) {
      if (!splitOnFloor(set)) keep(std::move(set), kind);
      continue;
    }
    ++recut;
    std::vector<std::pair<std::vector<int>, SegmentKind>> parts;
    for (auto& [root_id, piece] : pieces) {
      bool big = false;
      SegmentKind k = root_id < 0 ? SegmentKind::Background : classify(piece, false, &big, g.support_planes);
      if (k == SegmentKind::Object && partOfWall(piece, set, nullptr, g.support_planes)) k = SegmentKind::Background;
      if (!big || !splitOnFloor(piece)) parts.emplace_back(std::move(piece), k);
    }
    keepWithFixtures(parts, g.support_planes);
  }
  const int walls = wallPiecesToBackground(cloud, gp.panels, g.support_planes, kept);
  panels += walls;
  objects -= walls;
  if (gp.panels.join_rims) objects -= joinContainerRims(cloud, g.support_planes, kept, result.diagnostics);
  const int bumps = supportBumpsToBackground(g, pp.adjacency, gp.bump_angle, kept);
  objects -= bumps;
  const int cropped = cropPiecesToBackground(cloud, pp.pre, kept);
  objects -= cropped;
  result.addTiming("grouping", sw.lap());
  appendExpanded(g.pre, std::move(kept), result);
  trimSupportBand(*scan.cloud, g, gp.support_band, floor_voxel, result);
  int occluded = 0;
  for (const auto& pp : g.pairs) occluded += pp.contact == 0;
  result.diagnostics.notes.push_back(std::to_string(m) + " patches, " + std::to_string(g.pairs.size()) + " pairs (" +
                                     std::to_string(occluded) + " across occlusions), " +
                                     std::to_string(g.support_voxels.size()) + " support planes, " +
                                     std::to_string(objects) + " object candidates; model " + model.backend());
  if (panels || recut || nested || fixtures || carriers || bumps || cropped)
    result.diagnostics.notes.push_back(std::to_string(panels) + " furniture panels, " + std::to_string(fixtures) +
                                       " fixtures, " + std::to_string(carriers) + " parts under supports, " +
                                       std::to_string(bumps) + " support bumps and " + std::to_string(cropped) +
                                       " pieces cut by the crop box as background, " +
                                       std::to_string(recut) + " oversized groups cut again, " + std::to_string(nested) +
                                       " surfaces inside them as support");
  result.finalizeLabels(scan.cloud->size());
  result.addTiming("labels", sw.lap());
  if (evidence) {
    evidence->graph = std::move(g);
    evidence->probability = std::move(prob);
  }
  return result;
}

double agreement(const Evidence& e, const Segmentation& segmentation) {
  const PatchGraph& g = e.graph;
  const std::size_t m = g.patches.size();
  // Per patch, the label most of its points carry (the smallest among ties). A patch holds one
  // or a few labels, so a short list per patch beats a map per point (auto calls this for every
  // candidate of every scan).
  std::vector<std::vector<std::pair<std::uint32_t, int>>> votes(m);
  const auto& labels = segmentation.labels;
  for (std::size_t i = 0; i < labels.size() && i < g.pre.point_to_voxel.size(); ++i) {
    const int v = g.pre.point_to_voxel[i];
    if (v < 0) continue;
    const int p = g.voxel_patch[v];
    if (p < 0) continue;
    auto& list = votes[p];
    const std::uint32_t l = labels[i];
    auto it = std::find_if(list.begin(), list.end(), [l](const auto& e) { return e.first == l; });
    if (it == list.end()) list.emplace_back(l, 1);
    else ++it->second;
  }
  std::vector<std::uint32_t> label(m, 0);
  for (std::size_t p = 0; p < m; ++p) {
    int best = 0;
    for (const auto& [l, c] : votes[p])
      if (c > best || (c == best && best > 0 && l < label[p])) {
        best = c;
        label[p] = l;
      }
  }
  double sum = 0, weight = 0;
  for (std::size_t k = 0; k < g.pairs.size(); ++k) {
    const std::uint32_t la = label[g.pairs[k].a], lb = label[g.pairs[k].b];
    if (la == 0 && lb == 0) continue;
    const double w = g.weights[k];
    sum += w * (la == lb ? e.probability[k] : 1 - e.probability[k]);
    weight += w;
  }
  return weight > 0 ? sum / weight : 0.5;
}

double agreement(const Scan& scan, const Segmentation& segmentation, const Model& model) {
  return agreement(evidence(scan, model), segmentation);
}

}  // namespace rasor::grouping
