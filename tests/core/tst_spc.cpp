// Spectral clustering: the Nystrom method against dense eigendecompositions, the sparse kNN
// solver, k-means, and the spc segmenter on synthetic scenes with known answers.
#include <QtTest>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numeric>
#include <omp.h>
#include <set>

#include "common/library_compare.h"
#include "core/segmentation/segmenter.h"
#include "core/spectral/affinity.h"
#include "core/spectral/dense_eigen.h"
#include "core/spectral/kmeans.h"
#include "core/spectral/nystrom.h"
#include "core/spectral/random.h"
#include "core/spectral/sparse_graph.h"

using namespace rasor;
using namespace rasor::spectral;

namespace {

/// A 20 x 15 patch of points 1 cm apart, gently curved and jittered so no two distances tie,
/// with a colour ramp across it: one connected cloud of 300 points.
Features patch(std::uint64_t seed = 7) {
  Features f;
  SplitMix rng(seed);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 15; ++j) {
      const float x = 0.01f * i + 0.002f * static_cast<float>(rng.uniform() - 0.5);
      const float y = 0.01f * j + 0.002f * static_cast<float>(rng.uniform() - 0.5);
      f.xyz.emplace_back(x, y, 1.0f + 0.5f * x * x);
      f.rgb.emplace_back(0.3f + 0.02f * i, 0.5f, 0.4f);
    }
  return f;
}

KernelParams patchKernel() {
  KernelParams k;
  k.sigma_xyz = 0.006f;  // samples 1 cm apart: A stays well conditioned, no ridge needed
  k.sigma_rgb = 0.5f;
  k.cutoff = 3.f;
  return k;
}

/// Dense D^-1/2 W D^-1/2 eigendecomposition (ascending eigenvalues, as Eigen returns them).
Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> denseNormalised(const Eigen::MatrixXd& w) {
  const Eigen::VectorXd s = (w * Eigen::VectorXd::Ones(w.cols())).cwiseSqrt().cwiseInverse();
  return rasor::spectral::symmetricEigen(s.asDiagonal() * w * s.asDiagonal());
}

/// Distance between the subspaces spanned by the columns of two orthonormal bases (spectral
/// norm of the projector difference; 0 = same subspace, 1 = orthogonal directions).
double subspaceDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::MatrixXd d = a * a.transpose() - b * b.transpose();
  return rasor::spectral::symmetricEigen(d).eigenvalues().cwiseAbs().maxCoeff();
}

/// The block's eigenvectors with rows put back into feature order.
Eigen::MatrixXd inFeatureOrder(const Block& b, const Eigen::MatrixXd& v) {
  Eigen::MatrixXd out(v.rows(), v.cols());
  for (std::size_t i = 0; i < b.points().size(); ++i) out.row(b.points()[i]) = v.row(static_cast<Eigen::Index>(i));
  return out;
}

/// The Nystrom matrix W-hat = [A B; B^T B^T A^-1 B] of a block, built densely from the kernel
/// (A with `ridge` on its diagonal, as the block factorised it), in block order.
Eigen::MatrixXd explicitWhat(const Features& f, const KernelParams& kp, const Block& b, double ridge = 0) {
  const int n = static_cast<int>(b.size()), m = nystromSampleCount(b);
  const Kernel kernel(f, kp);
  Eigen::MatrixXd a(m, m), bm(m, n - m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) a(i, j) = kernel(b.points()[i], b.points()[j]);
    for (int j = m; j < n; ++j) bm(i, j - m) = kernel(b.points()[i], b.points()[j]);
  }
  a.diagonal().array() += ridge;
  Eigen::MatrixXd what(n, n);
  what << a, bm, bm.transpose(), bm.transpose() * a.ldlt().solve(bm);
  return what;
}

PointT pt(float x, float y, float z, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  PointT p;
  p.x = x; p.y = y; p.z = z; p.r = r; p.g = g; p.b = b; p.a = 255;
  return p;
}

/// Surface samples (every `step`) of the faces of an axis-aligned box that a sensor at the
/// origin sees, as a depth camera would (hidden faces would carry normals pointing the wrong way).
void addBox(Cloud& c, Eigen::Vector3f lo, Eigen::Vector3f hi, float step, std::uint8_t r, std::uint8_t g,
            std::uint8_t b) {
  const Eigen::Vector3f size = hi - lo, centre = 0.5f * (lo + hi);
  const int n[3] = {static_cast<int>(std::lround(size.x() / step)), static_cast<int>(std::lround(size.y() / step)),
                    static_cast<int>(std::lround(size.z() / step))};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      normal[axis] = side ? 1.f : -1.f;
      Eigen::Vector3f face = centre;
      face[axis] = side ? hi[axis] : lo[axis];
      if (normal.dot(-face) <= 0) continue;  // faces away from the sensor
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i <= n[u]; ++i)
        for (int j = 0; j <= n[v]; ++j) {
          Eigen::Vector3f p = face;
          p[u] = lo[u] + i * step;
          p[v] = lo[v] + j * step;
          c.push_back(pt(p.x(), p.y(), p.z(), r, g, b));
        }
    }
}

/// A 80 x 60 cm table (sensor y points down, the table 25 cm below the sensor) seen from above
/// and in front.
void addTable(Cloud& c, float step) {
  for (float x = -0.4f; x <= 0.4f; x += step)
    for (float z = 0.7f; z <= 1.3f; z += step) c.push_back(pt(x, 0.25f, z, 150, 120, 80));
}

Scan finish(Scan s) {
  s.cloud->width = static_cast<std::uint32_t>(s.cloud->size());
  s.cloud->height = 1;
  return s;
}

/// Three 10 cm boxes of different colours standing 6 cm apart on the table.
Scan threeBoxes() {
  Scan s;
  const float step = 0.004f;
  addTable(*s.cloud, step);
  const std::uint8_t colours[3][3] = {{170, 80, 70}, {80, 150, 90}, {80, 90, 170}};
  for (int b = 0; b < 3; ++b) {
    const float x0 = -0.05f + (b - 1) * 0.16f;
    addBox(*s.cloud, {x0, 0.15f, 0.95f}, {x0 + 0.1f, 0.25f, 1.05f}, step, colours[b][0], colours[b][1], colours[b][2]);
  }
  return finish(s);
}

/// A flat 20 x 6 x 20 cm box with an 8 cm cube standing on its middle, both the same colour:
/// nothing but the concave crease where they meet separates them.
Scan stackedBoxes() {
  Scan s;
  const float step = 0.004f;
  addTable(*s.cloud, step);
  addBox(*s.cloud, {-0.10f, 0.19f, 0.90f}, {0.10f, 0.25f, 1.10f}, step, 60, 90, 160);
  addBox(*s.cloud, {-0.04f, 0.11f, 0.96f}, {0.04f, 0.19f, 1.04f}, step, 60, 90, 160);
  return finish(s);
}

/// Which box (by x) a point of threeBoxes() belongs to, -1 for the table.
int boxOf(const PointT& p) { return p.y > 0.245f ? -1 : static_cast<int>(std::floor((p.x + 0.21f) / 0.16f)); }

/// Object segments as sets of input indices, for comparisons independent of numbering.
std::set<std::vector<int>> objectSets(const Segmentation& r) {
  std::set<std::vector<int>> out;
  for (const auto& s : r.segments)
    if (s.isObject()) out.insert(s.indices);
  return out;
}

}  // namespace

class TestSpc : public QObject {
  Q_OBJECT
 private slots:
  /// With every point a sample (m = n) B is empty, W-hat = A = W and Nystrom is exact: its
  /// leading eigenpairs must equal those of the dense normalised affinity, for both solvers.
  void nystromExactWhenEveryPointIsASample() {
    const Features f = patch();
    const KernelParams kp = patchKernel();
    const int n = static_cast<int>(f.size());
    const Kernel kernel(f, kp);
    Eigen::MatrixXd w(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) w(i, j) = kernel(i, j);
    const auto dense = denseNormalised(w);
    const int k = 6;
    const Eigen::MatrixXd u = dense.eigenvectors().rightCols(k);
    for (EigenSolver solver : {EigenSolver::Dense, EigenSolver::Lanczos}) {
      NystromOptions o;
      o.samples = n;
      o.solver = solver;
      const NystromGraph g = buildNystrom(f, kp, o);
      QCOMPARE(g.blocks.size(), std::size_t(1));
      QCOMPARE(g.ridge, 0.0);
      QCOMPARE(nystromSampleCount(*g.blocks[0]), n);
      const Spectrum s = g.blocks[0]->leading(k);
      QCOMPARE(s.values.size(), Eigen::Index(k));
      for (int j = 0; j < k; ++j) QVERIFY2(std::abs(s.values[j] - dense.eigenvalues()[n - 1 - j]) < 1e-8, qPrintable(QString::number(j)));
      QVERIFY(std::abs(s.values[0] - 1.0) < 1e-9);  // the trivial eigenvector of a connected graph
      const Eigen::MatrixXd v = inFeatureOrder(*g.blocks[0], s.vectors);
      QVERIFY((v.transpose() * v - Eigen::MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff() < 1e-8);
      QVERIFY2(subspaceDistance(v, u) < 1e-6, qPrintable(QString::number(subspaceDistance(v, u))));
    }
  }

  /// With m < n the one-shot method must give exactly the eigenvectors of the Nystrom matrix
  /// W-hat = [A B; B^T B^T A^-1 B] normalised by its own row sums (Fowlkes et al., appendix A):
  /// build W-hat densely here and compare. Also checks the normalised-cut values.
  void nystromMatchesExplicitApproximation() {
    const Features f = patch(11);
    const KernelParams kp = patchKernel();
    NystromOptions o;
    o.samples = 90;
    const NystromGraph g = buildNystrom(f, kp, o);
    QCOMPARE(g.blocks.size(), std::size_t(1));
    QCOMPARE(g.ridge, 0.0);
    const Block& b = *g.blocks[0];
    const int n = static_cast<int>(b.size()), m = nystromSampleCount(b);
    QCOMPARE(m, 90);
    const Eigen::MatrixXd what = explicitWhat(f, kp, b);
    const Eigen::VectorXd d = what * Eigen::VectorXd::Ones(n);
    QVERIFY((b.degrees() - d).cwiseAbs().maxCoeff() < 1e-8 * d.maxCoeff());
    const auto dense = denseNormalised(what);
    const int k = 5;
    for (EigenSolver solver : {EigenSolver::Dense, EigenSolver::Lanczos}) {
      NystromOptions os = o;
      os.solver = solver;
      const NystromGraph gs = buildNystrom(f, kp, os);
      const Spectrum s = gs.blocks[0]->leading(k);
      for (int j = 0; j < k; ++j) QVERIFY(std::abs(s.values[j] - dense.eigenvalues()[n - 1 - j]) < 1e-7);
      QVERIFY(subspaceDistance(s.vectors, dense.eigenvectors().rightCols(k)) < 1e-5);
    }
    // Ncut of "first t points in block order" against the dense W-hat.
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[i] = i;
    const std::vector<int> positions{30, 150, 250};
    const auto ncut = b.sweepNcut(order, positions);
    for (std::size_t t = 0; t < positions.size(); ++t) {
      const int p = positions[t];
      const double cut = what.topRightCorner(p, n - p).sum();
      const double expect = cut / d.head(p).sum() + cut / d.tail(n - p).sum();
      QVERIFY2(std::abs(ncut[t] - expect) < 1e-8, qPrintable(QString("%1 vs %2").arg(ncut[t]).arg(expect)));
    }
  }

  /// The plain Lanczos path of a factored block (A too dense for shift-invert: a wide kernel,
  /// samples close together) runs on L^-1 Q Q^T L^-T with Q Q^T formed once: its leading
  /// eigenpairs must still be those of the explicitly built, normalised W-hat.
  void factoredLanczosMatchesExplicitApproximation() {
    const Features f = patch(13);
    KernelParams kp = patchKernel();
    kp.sigma_xyz = 0.03f;
    NystromOptions o;
    o.samples = 150;
    o.solver = EigenSolver::Lanczos;
    const NystromGraph g = buildNystrom(f, kp, o);
    QCOMPARE(g.blocks.size(), std::size_t(1));
    const Block& b = *g.blocks[0];
    const int n = static_cast<int>(b.size()), m = nystromSampleCount(b);
    QCOMPARE(m, 150);
    const Eigen::MatrixXd what = explicitWhat(f, kp, b, g.ridge);
    const auto dense = denseNormalised(what);
    const int k = 4;
    const Spectrum s = b.leading(k);
    // A is far less well conditioned here than in the test above, which costs the dense
    // reference (W-hat through A's LDLT) about seven digits; a wrong permutation or scaling of
    // Q Q^T moves the eigenvalues in the second digit.
    // The path under test, not shift-invert or the dense fallback.
    QVERIFY2(b.note().rfind("lanczos m=", 0) == 0, b.note().c_str());
    for (int j = 0; j < k; ++j)
      QVERIFY2(std::abs(s.values[j] - dense.eigenvalues()[n - 1 - j]) < 1e-6,
               qPrintable(QString("%1 vs %2").arg(s.values[j], 0, 'g', 14).arg(dense.eigenvalues()[n - 1 - j], 0, 'g', 14)));
    QVERIFY(subspaceDistance(s.vectors, dense.eigenvectors().rightCols(k)) < 1e-4);
  }

  /// Nystrom with a third of the points as samples approximates the exact leading eigenvectors
  /// of W. On this smooth patch the approximation error is small but not zero, so the bound is
  /// loose (measured ~0.05 subspace distance for the first three; a bug gives ~1).
  void nystromApproximatesDenseAffinity() {
    const Features f = patch(3);
    KernelParams kp = patchKernel();
    kp.sigma_xyz = 0.012f;  // wider kernel: samples ~2 cm apart still see each other
    const int n = static_cast<int>(f.size());
    const Kernel kernel(f, kp);
    Eigen::MatrixXd w(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) w(i, j) = kernel(i, j);
    const auto dense = denseNormalised(w);
    NystromOptions o;
    o.samples = 100;
    const NystromGraph g = buildNystrom(f, kp, o);
    QCOMPARE(g.blocks.size(), std::size_t(1));
    const Spectrum s = g.blocks[0]->leading(3);
    const Eigen::MatrixXd v = inFeatureOrder(*g.blocks[0], s.vectors);
    const double dist = subspaceDistance(v, dense.eigenvectors().rightCols(3));
    QVERIFY2(dist < 0.2, qPrintable(QString::number(dist)));
    for (int j = 0; j < 3; ++j) QVERIFY(std::abs(s.values[j] - dense.eigenvalues()[n - 1 - j]) < 0.02);
  }

  /// Farthest-point samples spread out: the closest pair of samples is far apart compared with
  /// uniform sampling of the same size. Every mode gives m distinct, sorted indices.
  /// A cloud large enough for the kernel lists to be built by several threads: the blocks, their
  /// degrees, spectra (the deflated Lanczos path) and Ncut values must be bit-identical for one
  /// and two threads.
  void nystromSameForAnyThreadCount() {
    Features f;
    SplitMix rng(5);
    for (int i = 0; i < 160; ++i)
      for (int j = 0; j < 125; ++j) {
        const float x = 0.003f * i + 0.0006f * static_cast<float>(rng.uniform() - 0.5);
        const float y = 0.003f * j + 0.0006f * static_cast<float>(rng.uniform() - 0.5);
        f.xyz.emplace_back(x, y, 1.0f + 0.5f * x * x);
        f.rgb.emplace_back(0.3f + 0.002f * i, 0.5f, 0.4f + 0.002f * j);
      }
    QVERIFY(f.size() >= 16384);
    KernelParams kp;
    kp.sigma_xyz = 0.02f;
    kp.sigma_rgb = 0.5f;
    NystromOptions o;
    o.samples = 1200;  // samples ~1 cm apart: A too dense for shift-invert, the deflated Lanczos path
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const NystromGraph g1 = buildNystrom(f, kp, o);
    omp_set_num_threads(2);
    const NystromGraph g2 = buildNystrom(f, kp, o);
    omp_set_num_threads(saved);
    QCOMPARE(g1.samples, g2.samples);
    QCOMPARE(g1.uncovered, g2.uncovered);
    QCOMPARE(g1.blocks.size(), g2.blocks.size());
    QVERIFY(!g1.blocks.empty());
    for (std::size_t b = 0; b < g1.blocks.size(); ++b) {
      const Block& b1 = *g1.blocks[b];
      const Block& b2 = *g2.blocks[b];
      QCOMPARE(b1.points(), b2.points());
      QVERIFY((b1.degrees().array() == b2.degrees().array()).all());
      const Spectrum s1 = b1.leading(2), s2 = b2.leading(2);
      if (b1.size() > 1000) QVERIFY2(b1.note().find("deflated") != std::string::npos, b1.note().c_str());
      QVERIFY((s1.values.array() == s2.values.array()).all());
      QVERIFY((s1.vectors.array() == s2.vectors.array()).all());
      if (b1.size() < 4) continue;
      std::vector<int> order(b1.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      const std::vector<int> positions{1, static_cast<int>(order.size() / 2)};
      QCOMPARE(b1.sweepNcut(order, positions), b2.sweepNcut(order, positions));
    }
  }

  /// The recursive Ncut's children reuse the root's kernel lists restricted to them: the same
  /// graph, bit for bit, as a fresh build on the subset with every point a sample.
  void restrictedExactListsMatchAFreshBuild() {
    const Features f = patch();
    const KernelParams kp = patchKernel();
    const AffinityLists lists = exactAffinityLists(f, kp);
    std::vector<int> all(f.size()), part;
    std::iota(all.begin(), all.end(), 0);
    for (int i = 0; i < static_cast<int>(f.size()); ++i)
      if (i % 15 < 9 || i % 7 == 0) part.push_back(i);  // a strip plus scattered points: several blocks
    for (const auto& subset : {all, part}) {
      NystromOptions o;
      o.samples = static_cast<int>(subset.size());
      const NystromGraph fresh = buildNystrom(f.subset(subset), kp, o);
      const NystromGraph cached = buildExactNystrom(restrictAffinityLists(lists, subset), o);
      QCOMPARE(cached.samples, fresh.samples);
      QCOMPARE(cached.uncovered, fresh.uncovered);
      QCOMPARE(cached.blocks.size(), fresh.blocks.size());
      for (std::size_t b = 0; b < fresh.blocks.size(); ++b) {
        const Block& b1 = *fresh.blocks[b];
        const Block& b2 = *cached.blocks[b];
        QCOMPARE(b2.points(), b1.points());
        QVERIFY((b1.degrees().array() == b2.degrees().array()).all());
        if (b1.size() < 4) continue;
        const Spectrum s1 = b1.leading(2), s2 = b2.leading(2);
        QVERIFY((s1.values.array() == s2.values.array()).all());
        QVERIFY((s1.vectors.array() == s2.vectors.array()).all());
      }
    }
  }

  void samplingCoversTheCloud() {
    const Features f = patch();
    auto closest = [&](const std::vector<int>& s) {
      float best = INFINITY;
      for (std::size_t a = 0; a < s.size(); ++a)
        for (std::size_t b = a + 1; b < s.size(); ++b) best = std::min(best, (f.xyz[s[a]] - f.xyz[s[b]]).norm());
      return best;
    };
    for (Sampling mode : {Sampling::FarthestPoint, Sampling::Stratified, Sampling::Uniform}) {
      const auto s = selectSamples(f, 40, mode, 5);
      QCOMPARE(s.size(), std::size_t(40));
      QVERIFY(std::is_sorted(s.begin(), s.end()));
      QVERIFY(std::adjacent_find(s.begin(), s.end()) == s.end());
      QCOMPARE(selectSamples(f, 40, mode, 5), s);
    }
    const float fps = closest(selectSamples(f, 40, Sampling::FarthestPoint, 5));
    const float uni = closest(selectSamples(f, 40, Sampling::Uniform, 5));
    QVERIFY2(fps > 2 * uni && fps > 0.015f, qPrintable(QString("%1 %2").arg(fps).arg(uni)));
    QCOMPARE(selectSamples(f, 1000, Sampling::FarthestPoint, 1).size(), f.size());
  }

  /// Disconnected groups become separate blocks whose leading eigenvalue is 1.
  void disconnectedGroupsAreSeparateBlocks() {
    Features f = patch();
    const Features g2 = patch(9);
    for (std::size_t i = 0; i < g2.size(); ++i) {
      f.xyz.push_back(g2.xyz[i] + Eigen::Vector3f(0.5f, 0, 0));
      f.rgb.push_back(g2.rgb[i]);
    }
    NystromOptions o;
    o.samples = 150;
    KernelParams kp = patchKernel();
    kp.sigma_xyz = 0.01f;  // reach 3 cm > the ~2 cm sample spacing: each patch is one block
    const NystromGraph g = buildNystrom(f, kp, o);
    QCOMPARE(g.blocks.size(), std::size_t(2));
    QVERIFY(g.uncovered.empty());
    for (const auto& b : g.blocks) {
      QCOMPARE(b->size(), std::size_t(300));
      QVERIFY(std::abs(b->leading(2).values[0] - 1.0) < 1e-9);
    }
    QCOMPARE(g.blocks[0]->points().front() < 300, true);
  }

  /// The sparse kNN mode: shift-invert Lanczos agrees with the dense eigensolver on one block.
  void sparseGraphLanczosMatchesDense() {
    const Features f = patch();
    KernelParams kp = patchKernel();
    kp.sigma_xyz = 0.01f;
    KnnGraphOptions lanczos, dense;
    lanczos.dense_limit = 10;
    dense.dense_limit = 100000;
    const KnnGraph gl = buildKnnGraph(f, kp, lanczos), gd = buildKnnGraph(f, kp, dense);
    QCOMPARE(gl.blocks.size(), std::size_t(1));
    QVERIFY(gl.edges >= f.size() * 5);  // symmetric kNN: at least k/2 undirected edges per point
    const Spectrum sl = gl.blocks[0]->leading(4), sd = gd.blocks[0]->leading(4);
    QVERIFY(gl.blocks[0]->note().find("lanczos") != std::string::npos);
    for (int j = 0; j < 4; ++j) QVERIFY(std::abs(sl.values[j] - sd.values[j]) < 1e-8);
    QVERIFY(std::abs(sl.values[0] - 1.0) < 1e-9);
    QVERIFY(subspaceDistance(sl.vectors, sd.vectors) < 1e-6);
  }

  /// k-means++ with restarts finds three well separated clusters, the same for the same seed.
  void kmeansSeparatesClusters() {
    Eigen::MatrixXd x(90, 2);
    SplitMix rng(4);
    for (int i = 0; i < 90; ++i) {
      const int c = i % 3;
      x(i, 0) = 10.0 * c + rng.uniform();
      x(i, 1) = -5.0 * c + rng.uniform();
    }
    KMeansOptions o;
    o.k = 3;
    o.seed = 12;
    const auto r = kmeans(x, o);
    QCOMPARE(r.centres.rows(), Eigen::Index(3));
    for (int i = 0; i < 90; ++i) QCOMPARE(r.labels[i], i % 3);  // numbered by first appearance
    QCOMPARE(kmeans(x, o).labels, r.labels);
    QVERIFY(r.inertia < 90 * 0.5);
    QVERIFY(kmeans(Eigen::MatrixXd(0, 2), o).labels.empty());
  }

  /// Three boxes 6 cm apart: whatever the seed, spc returns exactly those three objects (and the
  /// table as support).
  void separatedBoxesAlwaysSplit() {
    const Scan scan = threeBoxes();
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    for (int seed : {1, 2, 3, 17}) {
      ParameterSet p = spc.defaults();
      p.set(spc.schema(), "seed", double(seed));
      const Segmentation r = spc.segment(scan, p, nullptr);
      QCOMPARE(r.objectCount(), std::size_t(3));
      std::set<int> boxes;
      for (const auto& s : r.segments) {
        if (!s.isObject()) continue;
        std::map<int, int> votes;
        for (int i : s.indices) ++votes[boxOf(scan.cloud->points[i])];
        QCOMPARE(votes.size(), std::size_t(1));  // only points of one box
        QVERIFY(votes.begin()->first >= 0);
        boxes.insert(votes.begin()->first);
      }
      QCOMPARE(boxes.size(), std::size_t(3));
      QVERIFY(std::any_of(r.segments.begin(), r.segments.end(), [](const Segment& s) { return s.kind == SegmentKind::Support; }));
    }
  }

  /// Two boxes of one colour, one standing on the other: Euclidean clustering cannot separate
  /// them, spc's crease term (concave contact) does.
  void stackedBoxesSplitAtTheCrease() {
    const Scan scan = stackedBoxes();
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    const Segmenter& euclidean = SegmenterRegistry::instance().get("euclidean");
    QCOMPARE(euclidean.segment(scan, euclidean.defaults(), nullptr).objectCount(), std::size_t(1));
    ParameterSet p = spc.defaults();
    QCOMPARE(spc.segment(scan, p, nullptr).objectCount(), std::size_t(2));
    p.set(spc.schema(), "crease_offset", 0.0);
    QCOMPARE(spc.segment(scan, p, nullptr).objectCount(), std::size_t(1));
  }

  /// Same input and seed, same labels, in every mode and k selection.
  /// Stairs (the library's stairs-1, second scan): each tread is a support of its own. With only
  /// the dominant plane removed, the spectral cut splits the other treads into object-sized
  /// pieces; with `max_supports` planes removed first, the objects on them are what is left.
  void furtherSupportsBeforeClustering() {
    const auto c = rasor::test::compareSetting("spc", "stairs/stairs-1.json", 1, "max_supports=1");
    QVERIFY2(c.f >= 0.8 && c.f > c.f_off + 0.3, qPrintable(QString("F %1, dominant plane only %2").arg(c.f).arg(c.f_off)));
    QVERIFY(c.on.diagnostics.planes.size() > c.off.diagnostics.planes.size());
  }

  void deterministic() {
    const Scan scan = threeBoxes();
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    for (const char* mode : {"nystrom", "sparse"})
      for (const char* k : {"eigengap", "fixed", "recursive"}) {
        ParameterSet p = spc.defaults();
        p.set(spc.schema(), "mode", std::string(mode));
        p.set(spc.schema(), "k_selection", std::string(k));
        p.set(spc.schema(), "seed", 42.0);
        const Segmentation a = spc.segment(scan, p, nullptr), b = spc.segment(scan, p, nullptr);
        QVERIFY2(a.labels == b.labels, qPrintable(QString("%1/%2").arg(mode, k)));
        QVERIFY(a.objectCount() >= 1);
        QCOMPARE(objectSets(a), objectSets(b));
      }
  }

  void emptyAndNanGiveNoSegments() {
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    Scan empty;
    const Segmentation e = spc.segment(empty, spc.defaults(), nullptr);
    QCOMPARE(e.segments.size(), std::size_t(0));
    QVERIFY(e.labels.empty());
    Scan nan;
    nan.cloud->resize(64);
    for (auto& p : nan.cloud->points) p = pt(NAN, NAN, NAN, 0, 0, 0);
    nan.cloud->width = 8;
    nan.cloud->height = 8;
    for (const char* mode : {"nystrom", "sparse"}) {
      ParameterSet p = spc.defaults();
      p.set(spc.schema(), "mode", std::string(mode));
      const Segmentation r = spc.segment(nan, p, nullptr);
      QCOMPARE(r.segments.size(), std::size_t(0));
      QCOMPARE(r.labels, std::vector<std::uint32_t>(64, 0));
    }
  }

  void schemaDeclaresEveryParameter() {
    const Segmenter& spc = SegmenterRegistry::instance().get("spc");
    for (const char* key : {"leaf_size", "mode", "k_selection", "clusters", "max_clusters", "ncut_max", "samples",
                            "sampling", "spatial_scale", "colour_scale", "crease_offset", "normal_scale", "seed"})
      QVERIFY2(spc.schema().find(key) != nullptr, key);
    for (const auto& s : spc.schema().specs()) {
      QVERIFY(!s.label.empty());
      QVERIFY(!s.help.empty());
    }
  }
};

QTEST_APPLESS_MAIN(TestSpc)
#include "tst_spc.moc"
