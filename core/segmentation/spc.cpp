#include "core/segmentation/spc.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "core/common/math.h"
#include "core/geometry/cell_index.h"
#include "core/geometry/moments.h"
#include "core/geometry/normals.h"
#include "core/geometry/plane.h"
#include "core/segmentation/factories.h"
#include "core/spectral/affinity.h"
#include "core/spectral/kmeans.h"
#include "core/spectral/nystrom.h"
#include "core/spectral/random.h"
#include "core/spectral/sparse_graph.h"

namespace rasor {

namespace {

using spectral::Block;
using spectral::Features;

/// Eigenvectors beyond the trivial one computed per block for the fixed / eigengap choice of k.
constexpr int kMaxExtrasPerBlock = 15;
/// Depth limit of the recursive bipartition (2^12 leaves is far beyond any scene).
constexpr int kMaxDepth = 12;
/// Candidate thresholds on the second eigenvector per bipartition (Shi & Malik use evenly spaced
/// values between its extremes).
constexpr int kSplitCandidates = 32;
/// A feature set with at most this many times the requested Nystrom samples takes every point as
/// a sample (at the root, and so at every level, which keeps the root's sample density): the
/// affinity is then exact instead of approximated, and its blocks skip the Cholesky factor of A
/// (NystromBlock's exact path, one sparse product per Lanczos step), which is cheaper than
/// approximating a part barely larger than the sample set. Chosen on the 45 mOSD learn scans
/// (candidate sets of 461-1910 voxels at m = 1000): 1.25, 1.5, 2, 3 and 5 all left every label
/// byte-identical; 2 makes every learn scan exact (spectral stage median about 37 -> 14-25 ms) while
/// the kernel lists and A of a larger set stay at most twice the sampled ones.
constexpr double kExactRatio = 2.0;

using Config = SpcConfig;

/// The affinity graph of one feature set, in blocks, for either mode.
struct Graph {
  std::vector<std::unique_ptr<Block>> blocks;
  double ridge = 0;
};

spectral::NystromOptions nystromOptions(const Config& c, int samples, std::uint64_t seed) {
  spectral::NystromOptions o;
  o.samples = samples;
  o.sampling = c.sampling;
  o.seed = seed;
  return o;
}

Graph buildGraph(const Features& f, const Config& c, int samples, std::uint64_t seed) {
  Graph g;
  if (c.nystrom) {
    auto ng = spectral::buildNystrom(f, c.kernel, nystromOptions(c, samples, seed));
    g.blocks = std::move(ng.blocks);
    g.ridge = ng.ridge;
  } else {
    spectral::KnnGraphOptions o;
    o.neighbours = c.neighbours;
    auto kg = spectral::buildKnnGraph(f, c.kernel, o);
    g.blocks = std::move(kg.blocks);
  }
  return g;
}

/// Rows of the first `k` eigenvectors, scaled to unit length (Ng, Jordan and Weiss).
Eigen::MatrixXd normalisedRows(const Eigen::MatrixXd& v, int k) {
  Eigen::MatrixXd y = v.leftCols(k);
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    const double len = y.row(i).norm();
    if (len > 1e-12) y.row(i) /= len;
  }
  return y;
}

/// Fixed k or the largest eigengap over the union of the blocks' spectra (the spectrum of the
/// whole block-diagonal affinity), then k-means per block on its share of the eigenvectors.
std::vector<std::vector<int>> clusterByEigenvectors(const Graph& g, const Config& c, std::vector<std::string>& notes) {
  std::vector<const Block*> blocks;
  for (const auto& b : g.blocks)
    if (static_cast<int>(b->size()) >= c.min_size) blocks.push_back(b.get());
  const int nb = static_cast<int>(blocks.size());
  const int cap = std::max(c.kselect == Config::K::Fixed ? c.k : c.k_max, nb);
  const int extras_max = std::min(cap - nb, kMaxExtrasPerBlock);
  std::vector<spectral::Spectrum> spectra(blocks.size());
  struct Entry {
    double value;
    int block, index;
  };
  std::vector<Entry> trivial, rest;
  for (int b = 0; b < nb; ++b) {
    spectra[b] = blocks[b]->leading(1 + extras_max);
    trivial.push_back({spectra[b].values[0], b, 0});
    for (Eigen::Index j = 1; j < spectra[b].values.size(); ++j)
      rest.push_back({spectra[b].values[j], b, static_cast<int>(j)});
  }
  auto desc = [](const Entry& a, const Entry& b) {
    return a.value != b.value ? a.value > b.value : (a.block != b.block ? a.block < b.block : a.index < b.index);
  };
  std::sort(rest.begin(), rest.end(), desc);
  int extras = 0;
  if (c.kselect == Config::K::Fixed) {
    extras = std::min<int>(std::max(0, c.k - nb), static_cast<int>(rest.size()));
  } else {
    // Gap after the k-th largest eigenvalue, k from the number of blocks (every block is one
    // cluster at least: splitting along a zero cut is always best) up to the bound.
    std::vector<double> all;
    for (const auto& e : trivial) all.push_back(e.value);
    std::sort(all.begin(), all.end(), std::greater<>());
    for (const auto& e : rest) all.push_back(e.value);
    double best_gap = -1;
    const int kmax = std::min<int>(cap, static_cast<int>(all.size()) - 1);
    for (int k = nb; k <= kmax; ++k) {
      const double gap = all[k - 1] - all[k];
      if (gap > best_gap + 1e-12) {
        best_gap = gap;
        extras = k - nb;
      }
    }
  }
  std::vector<int> per_block(blocks.size(), 1);
  for (int t = 0; t < extras; ++t) ++per_block[rest[t].block];
  notes.push_back("blocks " + std::to_string(nb) + ", k = " + std::to_string(nb + extras));

  std::vector<std::vector<int>> clusters;
  for (int b = 0; b < nb; ++b) {
    const auto& pts = blocks[b]->points();
    if (per_block[b] <= 1) {
      clusters.push_back(pts);
      continue;
    }
    spectral::KMeansOptions ko;
    ko.k = per_block[b];
    ko.restarts = c.restarts;
    ko.seed = spectral::deriveSeed(c.seed, 2000 + static_cast<std::uint64_t>(b));
    const auto km = spectral::kmeans(normalisedRows(spectra[b].vectors, per_block[b]), ko);
    const int kk = static_cast<int>(km.centres.rows());
    std::vector<std::vector<int>> parts(static_cast<std::size_t>(kk));
    for (std::size_t i = 0; i < pts.size(); ++i) parts[km.labels[i]].push_back(pts[i]);
    for (auto& p : parts) clusters.push_back(std::move(p));
  }
  return clusters;
}

/// Recursive two-way normalised cut (Shi & Malik): split along the second eigenvector at the
/// threshold of least Ncut, as long as that Ncut is below the bound and both sides are large
/// enough; every part is re-sampled and solved again.
class RecursiveNcut {
 public:
  RecursiveNcut(const Features& root, const Config& c)
      : root_(root), c_(c),
        samples_(root.size() <= kExactRatio * c.samples ? static_cast<int>(root.size()) : c.samples) {}

  std::vector<std::vector<int>> run() {
    std::vector<int> all(root_.size());
    std::iota(all.begin(), all.end(), 0);
    if (exact_) lists_ = spectral::exactAffinityLists(root_, c_.kernel);
    std::vector<double> guess;
    if (!root_.empty()) {
      // The Lanczos runs start from a guess of the second eigenvector (Block::setStart) instead
      // of Spectra's random vector: at the root the positions along the principal axis, a smooth
      // vector with most of its weight in the leading eigenvectors (root operator calls on the
      // 45 learn scans 4774 -> 4334); below it the parent's y on the part (child calls 2915 ->
      // 2574). The runs converge to the same tolerance: learn labels byte-identical.
      const Moments m = momentsOf(*root_.positions(), all);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.cov);
      const Eigen::Vector3d axis = es.eigenvectors().col(2);
      for (const auto& p : root_.xyz) guess.push_back(axis.dot(p.cast<double>() - m.mean));
    }
    split(all, 0, guess);
    return std::move(leaves_);
  }
  int calls() const { return calls_; }
  int rootSamples() const { return samples_; }
  const std::vector<std::string>& log() const { return log_; }

 private:
  /// The graph of `subset` with `m` samples. When every point is a sample it comes from the
  /// root's affinities restricted to the subset: the kernel depends on the pair of points only,
  /// so these are the lists a fresh build would compute, without the grid and kernel evaluations.
  Graph graphOf(const std::vector<int>& subset, int depth, int m) {
    const std::uint64_t seed = spectral::deriveSeed(c_.seed, 1 + static_cast<std::uint64_t>(calls_++));
    if (!exact_ || m < static_cast<int>(subset.size())) return buildGraph(depth == 0 ? root_ : root_.subset(subset), c_, m, seed);
    const spectral::NystromOptions o = nystromOptions(c_, m, seed);
    auto ng = depth == 0 ? spectral::buildExactNystrom(lists_, o)
                         : spectral::buildExactNystrom(spectral::restrictAffinityLists(lists_, subset), o);
    Graph g;
    g.blocks = std::move(ng.blocks);
    g.ridge = ng.ridge;
    return g;
  }

  /// @param guess the parent's y on `subset` (empty at the root): start of the Lanczos runs
  void split(const std::vector<int>& subset, int depth, const std::vector<double>& guess) {
    // Keep the sample density of the root problem, so every level sees the same approximation.
    const int m = depth == 0 ? samples_
                             : static_cast<int>(std::min<double>(
                                   subset.size(), std::max(64.0, std::round(double(samples_) * subset.size() /
                                                                            std::max<std::size_t>(1, root_.size())))));
    const Graph g = graphOf(subset, depth, m);
    for (const auto& b : g.blocks) {
      if (static_cast<int>(b->size()) < c_.min_size) continue;
      std::vector<int> pts(b->size());
      for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = subset[b->points()[i]];
      const int n = static_cast<int>(pts.size());
      if (n < 2 * c_.min_size || depth >= kMaxDepth) {
        leaves_.push_back(std::move(pts));
        continue;
      }
      if (!guess.empty()) {
        Eigen::VectorXd g0(n);
        for (int i = 0; i < n; ++i) g0[i] = guess[b->points()[i]];
        b->setStart(std::move(g0));
      }
      const spectral::Spectrum s = b->leading(2);
      if (s.values.size() < 2) {
        leaves_.push_back(std::move(pts));
        continue;
      }
      // Generalised eigenvector y = D^-1/2 v of (D - W) y = l D y.
      std::vector<double> y(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) y[i] = s.vectors(i, 1) / std::sqrt(b->degrees()[i]);
      std::vector<int> order(static_cast<std::size_t>(n));
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int c) { return y[a] < y[c]; });
      const double lo = y[order.front()], hi = y[order.back()];
      std::vector<int> positions;
      for (int t = 1; t < kSplitCandidates; ++t) {
        const double thr = lo + (hi - lo) * t / kSplitCandidates;
        const int pos = static_cast<int>(
            std::upper_bound(order.begin(), order.end(), thr, [&](double v, int i) { return v < y[i]; }) -
            order.begin());
        if (pos >= c_.min_size && pos <= n - c_.min_size && (positions.empty() || positions.back() != pos))
          positions.push_back(pos);
      }
      double best = std::numeric_limits<double>::infinity();
      int best_pos = -1;
      if (!positions.empty()) {
        const auto ncut = b->sweepNcut(order, positions);
        for (std::size_t t = 0; t < ncut.size(); ++t)
          if (ncut[t] < best) {
            best = ncut[t];
            best_pos = positions[t];
          }
      }
      if (log_.size() < 64) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "d%d n=%d l2=%.4f ncut=%.4f at %d%s (%s)", depth, n, s.values[1], best, best_pos,
                      best_pos >= 0 && best < c_.ncut_max ? " split" : "", b->note().c_str());
        log_.push_back(buf);
      }
      if (best_pos < 0 || !(best < c_.ncut_max)) {
        leaves_.push_back(std::move(pts));
        continue;
      }
      // Each side's points (root indices, ascending) with their y, the start of its own runs.
      std::vector<std::pair<int, double>> p, q;
      for (int i = 0; i < n; ++i) (i < best_pos ? p : q).emplace_back(pts[order[i]], y[order[i]]);
      std::sort(p.begin(), p.end());
      std::sort(q.begin(), q.end());
      // The side holding the lowest point goes first: the order of the parts (their seeds and
      // label order) must not depend on the arbitrary sign the eigensolver gives the vector.
      if (q.front().first < p.front().first) p.swap(q);
      for (const auto* side : {&p, &q}) {
        std::vector<int> part;
        std::vector<double> start;
        for (const auto& [r, v] : *side) {
          part.push_back(r);
          start.push_back(v);
        }
        split(part, depth + 1, start);
      }
    }
  }

  const Features& root_;
  const Config& c_;
  const int samples_;  ///< samples at the root: c_.samples, or every point (kExactRatio)
  /// Nystrom with every point a sample at every level (the children keep the root's density).
  const bool exact_ = c_.nystrom && samples_ >= static_cast<int>(root_.size());
  spectral::AffinityLists lists_;  ///< the root's affinities (every point a sample) when exact_
  std::vector<std::vector<int>> leaves_;
  std::vector<std::string> log_;
  int calls_ = 0;
};

/// Share of `seg` within `distance` of its least-squares plane.
double planarFraction(const Cloud& cloud, const std::vector<int>& seg, float distance) {
  if (seg.size() < 3) return 0;
  const Eigen::Vector4f pl = fitPlaneLeastSquares(cloud, seg);
  std::size_t in = 0;
  for (int i : seg) {
    const auto& p = cloud.points[i];
    if (std::abs(pl[0] * p.x + pl[1] * p.y + pl[2] * p.z + pl[3]) <= distance) ++in;
  }
  return static_cast<double>(in) / seg.size();
}

ParameterBinding<SpcConfig> spcBinding() {
  using C = SpcConfig;
  ParameterBinding<C> b;
  b.choice(&C::nystrom, "mode", "Eigen solver", {{"nystrom", true}, {"sparse", false}}, "nystrom",
              "nystrom: Fowlkes' Nystrom approximation from sampled points (fast); sparse: exact kNN affinity graph "
             "with a Lanczos solver (keeps small objects).")
      .choice(&C::kselect, "k_selection", "Number of clusters", {{"recursive", C::K::Recursive}, {"eigengap", C::K::Eigengap}, {"fixed", C::K::Fixed}}, "recursive",
              "eigengap: at the largest gap of the eigenvalues (bounded by max_clusters); fixed: 'clusters'; recursive: "
             "two-way normalised cuts until the Ncut exceeds ncut_max. Disconnected parts are always separate.")
      .number(&C::k, "clusters", "Clusters (fixed)", "", 1, 200, 1, 8,
              "Number of k-means clusters for k_selection = fixed (at least the number of disconnected parts).")
      .number(&C::k_max, "max_clusters", "Maximum clusters", "", 1, 200, 1, 30,
              "Upper bound of k for the eigengap choice.")
      .number(&C::ncut_max, "ncut_max", "Maximum Ncut", "", 0, 2, 0.005, 0.03,
              "Recursive mode: a part is split only while the best two-way normalised cut is below this.")
      .number(&C::samples, "samples", "Nystrom samples (m)", "voxels", 2, 20000, 10, 1000,
              "Number of sampled voxels that span the Nystrom approximation (recursive mode: a candidate set of at most "
             "twice this many voxels takes every voxel, i.e. the exact affinity).")
      .choice(&C::sampling, "sampling", "Sampling", {{"farthest", spectral::Sampling::FarthestPoint}, {"stratified", spectral::Sampling::Stratified}, {"uniform", spectral::Sampling::Uniform}}, "farthest",
              "How Nystrom samples are drawn: farthest-point order (covers the scene, samples stay apart), one per "
             "grid cell, or uniformly at random.")
      .number(&C::neighbours, "neighbours", "Graph neighbours (k)", "voxels", 2, 100, 1, 10,
              "Sparse mode: every voxel is joined to this many nearest voxels within the kernel support.")
      .number([](C& c) -> float& { return c.kernel.sigma_xyz; }, "spatial_scale", "Spatial scale", "m", 0.002, 0.5, 0.001, 0.02,
              "Sigma of the Gaussian on the distance between voxels.")
      .number([](C& c) -> float& { return c.kernel.sigma_rgb; }, "colour_scale", "Colour scale", "", 0, 2, 0.01, 0.5,
              "Sigma of the Gaussian on the RGB difference (channels 0..1); 0 ignores colour.")
      .number(&C::normal_scale, "normal_scale", "Normal scale", "deg", 0, 90, 1, 0,
              "Sigma of the Gaussian on the angle between surface normals; 0 ignores normals.")
      .number([](C& c) -> float& { return c.kernel.crease_offset; }, "crease_offset", "Crease offset", "m", 0, 0.1, 0.001, 0.03,
              "Points are pushed this far into their surface before the spatial Gaussian: concave creases (objects "
           "touching) weaken, convex edges (faces of one object) strengthen; 0 = plain distance.")
      .number(&C::normal_k, "normal_neighbours", "Normal neighbours", "voxels", 3, 50, 1, 10,
              "Voxels used to fit each normal (only when normal_scale > 0).")
      .number([](C& c) -> float& { return c.kernel.cutoff; }, "kernel_cutoff", "Kernel cutoff", "sigma", 1, 8, 0.1, 3,
              "Affinities beyond this many spatial sigmas are exactly 0 (sparse blocks).")
      .choice(&C::support, "support", "Support", {{"dominant_plane", C::Support::DominantPlane}, {"planar_segments", C::Support::PlanarSegments}, {"none", C::Support::None}}, "dominant_plane",
              "dominant_plane: remove the largest RANSAC plane and everything beneath it before clustering; "
             "planar_segments: cluster everything and call large planar segments support; none: all segments are objects.")
      .number(&C::plane_distance, "plane_distance", "Plane distance", "m", 0.002, 0.1, 0.001, 0.015,
              "Inlier distance of the support plane and of the planarity test.")
      .number(&C::support_min_size, "support_min_size", "Support minimum size", "voxels", 10, 1000000, 10, 1500,
              "A plane or planar segment needs this many voxels to count as support.")
      .number(&C::max_supports, "max_supports", "Support planes", "", 1, 10, 1, 3,
              "dominant_plane: after the dominant plane, further RANSAC planes whose connected pieces hold support_min_size voxels are support too (shelf boards, stair treads, a floor beside a table).")
      .number(&C::connect_tolerance, "connect_tolerance", "Connection tolerance", "m", 0.005, 0.2, 0.001, 0.02,
              "Clusters are split into pieces whose voxels are at most this far apart.")
      .number(&C::min_size, "min_segment_size", "Minimum segment size", "voxels", 1, 100000, 1, 50,
              "Smaller pieces are dropped as noise.")
      .number(&C::restarts, "kmeans_restarts", "k-means restarts", "", 1, 100, 1, 5,
              "Independent k-means++ seedings; the lowest inertia wins.")
      .number(&C::seed, "seed", "Random seed", "", 0, 1000000, 1, 1,
              "Seed of the RANSAC, sampling and k-means generators: same input and seed, same labels.")
      .derive([](C& c) { c.kernel.sigma_normal = static_cast<float>(c.normal_scale * kDegToRad); });
  bindObjectLimits(b, &C::limits);
  bindPanelRule(b, &C::panels);
  return b;
}

}  // namespace

SpcSegmenter::SpcSegmenter() : AlgorithmSegmenter(spcBinding()) {}

VoxelSegments SpcSegmenter::segmentVoxels(VoxelFrame& frame, const SpcConfig& c) const {
  const Cloud& cloud = frame.cloud();
  const std::size_t n = cloud.size();
  VoxelSegments out;
  std::vector<int> candidates(n);
  std::iota(candidates.begin(), candidates.end(), 0);

  // --- Support ------------------------------------------------------------------------------
  if (c.support == Config::Support::DominantPlane && n >= 3) {
    RansacOptions o;
    o.distance = c.plane_distance;
    o.iterations = 300;
    o.seed = static_cast<std::uint32_t>(c.seed);
    const PlaneFit plane = ransacPlane(cloud, candidates, o);
    if (plane.valid() && static_cast<int>(plane.inliers.size()) >= c.support_min_size) {
      // The normal points towards the sensor; whatever lies beyond the plane is under the table.
      const Eigen::Vector4f& pl = plane.coefficients;
      std::vector<char> on(n, 0);
      for (int i : plane.inliers) on[i] = 1;
      std::vector<int> below, rest;
      for (std::size_t i = 0; i < n; ++i) {
        if (on[i]) continue;
        const auto& p = cloud.points[i];
        (pl[0] * p.x + pl[1] * p.y + pl[2] * p.z + pl[3] < -c.plane_distance ? below : rest).push_back(static_cast<int>(i));
      }
      out.push_back({plane.inliers, SegmentKind::Support});
      if (!below.empty()) out.push_back({below, SegmentKind::Background});
      candidates.swap(rest);
      PlaneDiagnostic d;
      d.coefficients = pl;
      d.inliers = static_cast<int>(plane.inliers.size());
      frame.diagnostics.planes.push_back(d);
      // Further supports: their connected pieces of support_min_size voxels (a box face in line
      // with a plane elsewhere is no support); nothing beneath them is removed.
      for (int round = 1; round < c.max_supports && static_cast<int>(candidates.size()) >= c.support_min_size; ++round) {
        o.seed = static_cast<std::uint32_t>(c.seed) + static_cast<std::uint32_t>(round);
        const PlaneFit more = ransacPlane(cloud, candidates, o);
        if (!more.valid() || static_cast<int>(more.inliers.size()) < c.support_min_size) break;
        std::vector<char> taken(n, 0);
        int kept = 0;
        for (auto& piece : cellClusters(cloud, more.inliers, c.connect_tolerance, c.support_min_size,
                                        std::numeric_limits<int>::max())) {
          for (int i : piece) taken[i] = 1;
          kept += static_cast<int>(piece.size());
          out.push_back({std::move(piece), SegmentKind::Support});
        }
        if (!kept) break;
        std::vector<int> rest;
        for (int i : candidates)
          if (!taken[i]) rest.push_back(i);
        candidates.swap(rest);
        PlaneDiagnostic dm;
        dm.coefficients = more.coefficients;
        dm.inliers = kept;
        frame.diagnostics.planes.push_back(dm);
      }
    } else {
      frame.diagnostics.notes.push_back("no support plane found");
    }
  }
  frame.stage("support", 0.2);

  // --- Affinity features -------------------------------------------------------------------
  std::vector<Eigen::Vector3f> normals;
  const bool need_normals = c.kernel.sigma_normal > 0 || c.kernel.crease_offset > 0;
  if (need_normals && !candidates.empty())
    normals = estimateNormalsKnn(cloud, c.normal_k, frame.preprocess.leaf > 0 ? frame.preprocess.leaf : 0.01f, &candidates);
  const Features features = spectral::makeFeatures(cloud, candidates, normals.empty() ? nullptr : &normals);
  frame.stage("features", 0.3);

  // --- Spectral clustering -----------------------------------------------------------------
  std::vector<std::vector<int>> clusters;  // feature indices
  if (!features.empty()) {
    if (c.kselect == Config::K::Recursive) {
      RecursiveNcut rec(features, c);
      clusters = rec.run();
      frame.stage("spectral", 0.8);
      frame.diagnostics.notes.push_back("recursive ncut: " + std::to_string(rec.calls()) + " solves, " +
                                         std::to_string(clusters.size()) + " parts, " + std::to_string(features.size()) +
                                         " features, " + std::to_string(rec.rootSamples()) + " root samples");
      for (const auto& l : rec.log()) frame.diagnostics.notes.push_back(l);
    } else {
      const Graph g = buildGraph(features, c, c.samples, spectral::deriveSeed(c.seed, 1));
      frame.stage("affinity", 0.45);
      clusters = clusterByEigenvectors(g, c, frame.diagnostics.notes);
      if (g.ridge > 0) frame.diagnostics.notes.push_back("nystrom ridge " + std::to_string(g.ridge));
      frame.stage("eigen+kmeans", 0.8);
    }
  }

  // --- Connected pieces, noise, planar support -----------------------------------------------
  for (auto& cl : clusters) {
    for (int& i : cl) i = candidates[i];
    std::sort(cl.begin(), cl.end());
    auto pieces = cellClusters(cloud, cl, c.connect_tolerance, c.min_size, std::numeric_limits<int>::max());
    for (auto& p : pieces) {
      const bool planar_support = c.support != Config::Support::None &&
                                  static_cast<int>(p.size()) >= c.support_min_size &&
                                  planarFraction(cloud, p, c.plane_distance) >= 0.9;
      out.push_back({std::move(p), planar_support ? SegmentKind::Support : SegmentKind::Object});
    }
  }
  applyObjectLimits(cloud, c.limits, out);
  applyPanelRule(cloud, c.panels, out, frame.diagnostics, frame.preprocess.leaf);
  frame.stage("pieces", 0.95);
  return out;
}

std::unique_ptr<Segmenter> makeSpcSegmenter() { return std::make_unique<SpcSegmenter>(); }

}  // namespace rasor
