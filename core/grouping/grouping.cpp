#include "core/grouping/grouping.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <tuple>

#include "core/common/timer.h"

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

float majorLength(const Cloud& cloud, const std::vector<int>& idx) {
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
  // A uniform bar of length L has standard deviation L / sqrt(12).
  return static_cast<float>(std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(2))));
}

}  // namespace

const ParameterBinding<GroupingParams>& groupingBinding() {
  using G = GroupingParams;
  static const auto binding = [] {
    ParameterBinding<G> b;
    b.number(&G::stop_probability, "stop_probability", "Stopping probability", "", 0.01, 0.99, 0.01, 0.5,
             "Patches are joined while the contact-weighted evidence P(same) - this is positive between two groups.")
        .number(&G::min_object_size, "min_object_size", "Minimum object size", "voxels", 1, 100000, 1, 40,
                "Smaller groups join the neighbouring object with the most evidence, or are dropped.")
        .number(&G::max_object_size, "max_object_size", "Maximum object size", "voxels", 10, 10000000, 100, 20000,
                "Larger groups are background, not object candidates.")
        .number(&G::max_object_length, "max_object_length", "Maximum object length", "m", 0.05, 10, 0.05, 0.6,
                "Groups longer than this along their main axis are background (table edges, walls).")
        .number(&G::support_fraction, "support_fraction", "Support fragment fraction", "", 0, 1, 0.05, 0.7,
                "Groups with at least this fraction of voxels within the margin of a support plane are support.");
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

Segmentation segment(const Scan& scan, const ParameterSet& params, const Model& model, ProgressSink* progress) {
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
  const std::vector<double> prob = model.probabilities(g.features);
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
  for (int p = 0; p < m; ++p) {
    const int t = final_group[group_of[p]];
    if (t >= 0) sets[t].insert(sets[t].end(), g.patch_voxels[p].begin(), g.patch_voxels[p].end());
  }
  const int max_object = gp.max_object_size;
  const float max_length = gp.max_object_length;
  const double support_fraction = gp.support_fraction;
  const float margin = pp.support_margin;
  std::vector<std::vector<int>> voxel_sets;
  std::vector<SegmentKind> kinds;
  for (std::size_t s = 0; s < g.support_voxels.size(); ++s) {
    voxel_sets.push_back(g.support_voxels[s]);
    kinds.push_back(SegmentKind::Support);
    PlaneDiagnostic d;
    d.coefficients = g.support_planes[s];
    d.inliers = static_cast<int>(g.support_voxels[s].size());
    d.height = -g.support_planes[s][3];
    result.diagnostics.planes.push_back(d);
  }
  int objects = 0;
  for (auto& set : sets) {
    if (set.empty()) continue;
    std::sort(set.begin(), set.end());
    SegmentKind kind = SegmentKind::Object;
    int on = 0;
    for (int i : set) {
      const auto& q = cloud.points[i];
      for (const auto& pl : g.support_planes)
        if (std::abs(pl[0] * q.x + pl[1] * q.y + pl[2] * q.z + pl[3]) <= margin) {
          ++on;
          break;
        }
    }
    if (!g.support_planes.empty() && on >= support_fraction * double(set.size()))
      kind = SegmentKind::Support;
    else if (static_cast<int>(set.size()) < min_object)
      kind = SegmentKind::Background;
    else if (static_cast<int>(set.size()) > max_object || majorLength(cloud, set) > max_length)
      kind = SegmentKind::Background;
    objects += kind == SegmentKind::Object;
    voxel_sets.push_back(std::move(set));
    kinds.push_back(kind);
  }
  result.addTiming("grouping", sw.lap());
  auto expanded = g.pre.expand(voxel_sets);
  for (std::size_t s = 0; s < voxel_sets.size(); ++s) {
    Segment seg;
    seg.indices = std::move(expanded[s]);
    seg.kind = kinds[s];
    result.segments.push_back(std::move(seg));
  }
  int occluded = 0;
  for (const auto& pp : g.pairs) occluded += pp.contact == 0;
  result.diagnostics.notes.push_back(std::to_string(m) + " patches, " + std::to_string(g.pairs.size()) + " pairs (" +
                                     std::to_string(occluded) + " across occlusions), " +
                                     std::to_string(g.support_voxels.size()) + " support planes, " +
                                     std::to_string(objects) + " object candidates; model " + model.backend());
  result.finalizeLabels(scan.cloud->size());
  result.addTiming("labels", sw.lap());
  return result;
}

double agreement(const Evidence& e, const Segmentation& segmentation) {
  const PatchGraph& g = e.graph;
  const std::size_t m = g.patches.size();
  std::vector<std::map<std::uint32_t, int>> votes(m);
  const auto& labels = segmentation.labels;
  for (std::size_t i = 0; i < labels.size() && i < g.pre.point_to_voxel.size(); ++i) {
    const int v = g.pre.point_to_voxel[i];
    if (v < 0) continue;
    const int p = g.voxel_patch[v];
    if (p >= 0) ++votes[p][labels[i]];
  }
  std::vector<std::uint32_t> label(m, 0);
  for (std::size_t p = 0; p < m; ++p) {
    int best = 0;
    for (const auto& [l, c] : votes[p])
      if (c > best) {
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
