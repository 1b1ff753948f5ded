#include "core/spectral/nystrom.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <Spectra/SymEigsSolver.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/geometry/cell_index.h"
#include "core/spectral/dense_eigen.h"
#include "core/spectral/random.h"
#include "core/spectral/threads.h"

namespace rasor::spectral {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

/// Affinities below this are treated as 0 (they would only add structural non-zeros).
constexpr double kMinAffinity = 1e-6;
/// Average non-zeros per row of A up to which the shift-invert solver (which factorises
/// A^2 + B B^T, whose pattern reaches twice as far) is tried first; measured on mOSD scans.
constexpr double kShiftInvertMaxPerRow = 40;
/// Most samples for which the plain Lanczos path forms Q Q^T (m x m doubles: 72 MB at 3000);
/// above, it passes over Q in every step.
constexpr int kGramMaxSamples = 3000;
/// Restarts the plain Lanczos solver gets before the shift-invert one is tried instead.
constexpr int kPlainMaxRestarts = 30;
/// Fewest points for which the kernel lists are built by several threads. A scan's voxels are a
/// millisecond's work (1-2 thousand points): there the second thread's start and the join cost
/// more than they save, many milliseconds when the machine is busy and the thread waits for a
/// core (mOSD learn under load: spectral stage 67 -> 47 ms median on one thread).
constexpr std::size_t kParallelMinPoints = 16384;
/// Smallest acceptable squared Cholesky pivot of the unit-diagonal block A; smaller means two
/// samples are nearly the same point and A^-1 would amplify rounding, so a ridge is added.
constexpr double kMinPivot = 1e-8;

std::vector<int> farthestPoint(const Features& f, int m, std::uint64_t seed) {
  const std::size_t n = f.size();
  std::vector<float> x(n), y(n), z(n), mind(n, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = f.xyz[i].x();
    y[i] = f.xyz[i].y();
    z[i] = f.xyz[i].z();
  }
  SplitMix rng(seed);
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(m));
  std::size_t cur = static_cast<std::size_t>(rng.below(n));
  for (int t = 0; t < m; ++t) {
    out.push_back(static_cast<int>(cur));
    // A chosen point gets -1, which min() keeps forever, so it is never chosen again.
    mind[cur] = -1.f;
    const float cx = x[cur], cy = y[cur], cz = z[cur];
    float* md = mind.data();
    // Update and first index of the maximum in one pass (ties go to the lower index).
    float best = -std::numeric_limits<float>::infinity();
    std::size_t arg = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float dx = x[i] - cx, dy = y[i] - cy, dz = z[i] - cz;
      const float d = std::min(md[i], dx * dx + dy * dy + dz * dz);
      md[i] = d;
      if (d > best) {
        best = d;
        arg = i;
      }
    }
    cur = arg;
    if (mind[cur] < 0) break;  // all points taken
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> stratified(const Features& f, int m, std::uint64_t seed) {
  const std::size_t n = f.size();
  Eigen::Vector3f lo = f.xyz[0], hi = f.xyz[0];
  for (const auto& p : f.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Shrink the cell until at least m cells are occupied.
  float e = std::max((hi - lo).norm(), 1e-3f);
  std::vector<std::pair<std::uint64_t, int>> keyed(n);
  std::size_t cells = 0;
  for (int pass = 0; pass < 60; ++pass) {
    const float inv = 1.f / e;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f c = ((f.xyz[i] - lo) * inv).array().floor();
      const auto u = [](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v)) & 0x1FFFFF; };
      keyed[i] = {(u(c.z()) << 42) | (u(c.y()) << 21) | u(c.x()), static_cast<int>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    cells = 0;
    for (std::size_t a = 0; a < n; ++a) cells += (a == 0 || keyed[a].first != keyed[a - 1].first) ? 1 : 0;
    if (cells >= static_cast<std::size_t>(m) || e < 1e-4f) break;
    e *= 0.8f;
  }
  // One random member per cell.
  SplitMix rng(seed);
  std::vector<int> pick;
  pick.reserve(cells);
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b < n && keyed[b].first == keyed[a].first) ++b;
    pick.push_back(keyed[a + rng.below(b - a)].second);
    a = b;
  }
  // Keep m of the cells (partial Fisher-Yates), or top up with random other points.
  const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(m), n);
  if (pick.size() > want) {
    for (std::size_t i = 0; i < want; ++i) std::swap(pick[i], pick[i + rng.below(pick.size() - i)]);
    pick.resize(want);
  } else if (pick.size() < want) {
    std::vector<char> taken(n, 0);
    for (int p : pick) taken[p] = 1;
    std::vector<int> rest;
    for (std::size_t i = 0; i < n; ++i)
      if (!taken[i]) rest.push_back(static_cast<int>(i));
    for (std::size_t i = 0; pick.size() < want; ++i) {
      std::swap(rest[i], rest[i + rng.below(rest.size() - i)]);
      pick.push_back(rest[i]);
    }
  }
  std::sort(pick.begin(), pick.end());
  return pick;
}

std::vector<int> uniform(std::size_t n, int m, std::uint64_t seed) {
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  SplitMix rng(seed);
  const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(m), n);
  for (std::size_t i = 0; i < want; ++i) std::swap(all[i], all[i + rng.below(n - i)]);
  all.resize(want);
  std::sort(all.begin(), all.end());
  return all;
}

/// y = (M - sigma B)^-1 x for the pencil (M, B) through an LDL^T factor of sigma B - M, which is
/// positive definite when sigma exceeds the largest pencil eigenvalue (about 1 here).
class PencilShiftInvert {
 public:
  using Scalar = double;
  PencilShiftInvert(const SpMat& m, const SpMat& b) : m_(m), b_(b) {}
  Eigen::Index rows() const { return m_.rows(); }
  Eigen::Index cols() const { return m_.cols(); }
  void set_shift(const Scalar& sigma) {
    ldlt_.compute(SpMat(sigma * b_ - m_));
    ok_ = ldlt_.info() == Eigen::Success;
  }
  void perform_op(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, m_.rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, m_.rows());
    y = -ldlt_.solve(x);
  }
  bool ok() const { return ok_; }

 private:
  const SpMat& m_;
  const SpMat& b_;
  Eigen::SimplicialLDLT<SpMat> ldlt_;
  bool ok_ = false;
};

/// The Cholesky factor of Abar_reg = D^-1/2 (A + r I) D^-1/2 taken from the factor
/// P^T L L^T P of A + r I, which is already there for the degrees: Abar_reg = F F^T with
/// F = D^-1/2 P^T L. Spectra only needs F^-1 x and F^-T x.
class ScaledCholesky {
 public:
  using Scalar = double;
  ScaledCholesky(const Eigen::SimplicialLLT<SpMat>& llt, const Eigen::VectorXd& s) : llt_(llt), s_(s) {}
  Eigen::Index rows() const { return s_.size(); }
  Eigen::Index cols() const { return s_.size(); }
  void lower_triangular_solve(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, s_.size());
    Eigen::Map<Eigen::VectorXd> y(y_out, s_.size());
    y = llt_.permutationP() * x.cwiseQuotient(s_);
    llt_.matrixL().solveInPlace(y);
  }
  void upper_triangular_solve(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, s_.size());
    Eigen::Map<Eigen::VectorXd> y(y_out, s_.size());
    y = llt_.matrixU().solve(x);
    y = (llt_.permutationPinv() * y).eval().cwiseQuotient(s_);
  }

 private:
  const Eigen::SimplicialLLT<SpMat>& llt_;
  const Eigen::VectorXd& s_;
};

/// Q Q^T of the factored operator below for Q = P S X, X = [Abar Bbar], S = diag(inv_s):
/// H = X X^T (lower triangle, in the samples' own order), the permutation and scaling kept
/// apart (NystromBlock::gramOfQ).
struct Gram {
  Eigen::MatrixXd h;
  const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>* perm = nullptr;
  Eigen::VectorXd inv_s;
};

/// The operator of the plain Lanczos path, optionally with a known unit eigenvector y1 of
/// eigenvalue 1 moved to 0 (C - y1 y1^T), in one of three forms:
/// - Factored: C = L^-1 M L^-T on the pencil (M, Abar), M = Abar^2 + Bbar Bbar^T, Abar = F F^T
///   with F = D^-1/2 P^T L (P^T L L^T P the factor of A), as C = L^-1 Q Q^T L^-T for
///   Q = P D^1/2 [Abar Bbar] (m x n). Up to kGramMaxSamples samples with Q Q^T formed once
///   (`Gram`): two triangular solves and one dense m x m product per step. A sample's row of Q
///   holds about n / m times as many non-zeros as the kernel reaches samples, so the two passes
///   over Q that a step would otherwise take cost more than forming Q Q^T once after a few
///   dozen steps (5 mm voxels: 44-102 steps per block, spectral 192 -> 119 ms).
/// - Factored with Q itself (more samples: Q Q^T would take too much memory), the permutation
///   and the scaling folded into Q once: two triangular solves and two passes over Q.
/// - Exact (B empty, see NystromBlock::exact_): the block's normalised affinity Abar itself,
///   passed as `l` without q; one product.
/// One type for all forms keeps a single Spectra solver instantiation.
class PlainOperator {
 public:
  using Scalar = double;
  /// @param q the factored form's Q, or null for the exact form (y = l x)
  /// @param y1 deflated eigenvector or null
  PlainOperator(const SpMat& l, const SpMat* q, const Eigen::VectorXd* y1)
      : l_(l), q_(q), y1_(y1), t_(q ? q->cols() : 0) {}
  /// The factored form with Q Q^T formed once.
  PlainOperator(const SpMat& l, const Gram& g, const Eigen::VectorXd* y1)
      : l_(l), g_(&g), y1_(y1), t_(l.rows()), u_(l.rows()) {}
  Eigen::Index rows() const { return l_.rows(); }
  Eigen::Index cols() const { return l_.cols(); }
  void perform_op(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, l_.rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, l_.rows());
    const double c = y1_ ? y1_->dot(x) : 0.0;
    if (g_) {
      y = x;
      l_.adjoint().triangularView<Eigen::Upper>().solveInPlace(y);
      // Q Q^T y = P S H S P^T y.
      const auto& perm = g_->perm->indices();
      for (Eigen::Index r = 0; r < u_.size(); ++r) u_[r] = y[perm[r]] * g_->inv_s[r];
      t_.noalias() = g_->h.selfadjointView<Eigen::Lower>() * u_;
      for (Eigen::Index r = 0; r < u_.size(); ++r) y[perm[r]] = t_[r] * g_->inv_s[r];
      l_.triangularView<Eigen::Lower>().solveInPlace(y);
    } else if (!q_) {
      y.noalias() = l_ * x;
    } else {
      y = x;
      l_.adjoint().triangularView<Eigen::Upper>().solveInPlace(y);
      t_.noalias() = q_->transpose() * y;
      y.noalias() = *q_ * t_;
      l_.triangularView<Eigen::Lower>().solveInPlace(y);
    }
    if (y1_) y -= c * *y1_;
  }

 private:
  const SpMat& l_;
  const SpMat* q_ = nullptr;
  const Gram* g_ = nullptr;
  const Eigen::VectorXd* y1_;
  mutable Eigen::VectorXd t_, u_;
};

/// Runs a Spectra solver; false when it throws (a NaN in its tridiagonal step after a bad
/// factorisation), does not converge, or returns non-finite values.
template <typename Solver>
bool runSolver(Solver& solver, Spectra::SortRule rule, int max_restarts = 1000, const Eigen::VectorXd* start = nullptr) {
  try {
    if (start) solver.init(start->data());
    else solver.init();
    solver.compute(rule, max_restarts, 1e-10);
  } catch (const std::exception&) {
    return false;
  }
  return solver.info() == Spectra::CompInfo::Successful && solver.eigenvalues().allFinite() &&
         solver.eigenvectors().allFinite();
}

/// Orders eigenpairs by descending eigenvalue.
void sortDescending(const Eigen::VectorXd& values, const Eigen::MatrixXd& vectors, Spectrum& out) {
  std::vector<int> idx(static_cast<std::size_t>(values.size()));
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return values[a] > values[b]; });
  out.values.resize(values.size());
  out.vectors.resize(vectors.rows(), values.size());
  for (std::size_t j = 0; j < idx.size(); ++j) {
    out.values[j] = values[idx[j]];
    out.vectors.col(j) = vectors.col(idx[j]);
  }
}

class NystromBlock : public Block {
 public:
  NystromBlock(std::vector<int> points, int m, SpMat a, SpMat b, EigenSolver solver, int dense_limit)
      : m_(m), a_(std::move(a)), b_(std::move(b)), solver_(solver), dense_limit_(dense_limit) {
    const SerialEigenScope serial;
    points_ = std::move(points);
    // Every point a sample (B empty): W-hat = A A^-1 A = A, whatever A^-1 is. Degrees, the
    // eigenpairs and the Ncut sweep then need A only, and the factorisation (the ordering and
    // the numeric factor, about half of such a block's cost) is skipped.
    exact_ = b_.cols() == 0;
    if (!exact_) factorA();
    // Degrees of W-hat without forming C: [A 1 + B 1; B^T 1 + B^T A^-1 (B 1)].
    const Eigen::VectorXd a1 = a_ * Eigen::VectorXd::Ones(m_);
    const Eigen::VectorXd b1 = b_ * Eigen::VectorXd::Ones(b_.cols());
    g_total_ = a1 + b1;
    degrees_.resize(static_cast<Eigen::Index>(points_.size()));
    degrees_.head(m_) = g_total_;
    if (b_.cols() > 0) degrees_.tail(b_.cols()) = b_.transpose() * Eigen::VectorXd::Ones(m_) + b_.transpose() * solveA(b1);
    vol_total_ = degrees_.sum();
    // The approximation can make a degree tiny or negative far from every sample; clamp so the
    // normalisation stays finite (such points get a near-zero embedding row).
    const double floor = 1e-6 * std::max(1.0, degrees_.maxCoeff());
    clamped_ = 0;
    for (Eigen::Index i = 0; i < degrees_.size(); ++i)
      if (!(degrees_[i] > floor)) {
        degrees_[i] = floor;
        ++clamped_;
      }
    const Eigen::VectorXd inv_sqrt = degrees_.cwiseSqrt().cwiseInverse();
    s_samples_ = inv_sqrt.head(m_);
    abar_ = a_;
    scale(abar_, s_samples_, s_samples_);
    bbar_ = b_;
    if (b_.cols() > 0) scale(bbar_, s_samples_, inv_sqrt.tail(b_.cols()));
  }

  int samples() const { return m_; }
  double ridge() const { return ridge_; }

  Spectrum leading(int count) const override {
    const SerialEigenScope serial;
    const int k = std::clamp(count, 1, m_);
    const bool dense = solver_ == EigenSolver::Dense || m_ <= 2 * k + 2 ||
                       (solver_ == EigenSolver::Auto && m_ <= dense_limit_);
    if (!dense) {
      Spectrum s;
      if (lanczos(k, s)) return s;
    }
    if (!dense && m_ > kDenseFallbackMax) {
      note_ = "eigensolver failed, m=" + std::to_string(m_);
      return trivialSpectrum(degrees_);
    }
    return denseSolve(k);
  }

  std::vector<double> sweepNcut(const std::vector<int>& order, const std::vector<int>& positions) const override {
    // W-hat = G A^-1 G^T with G = [A; B^T], so cut(P, Q) = (G^T 1_P)^T A^-1 (G^T 1_Q).
    if (exact_) return sweepExact(order, positions);
    const SerialEigenScope serial;
    std::vector<double> out;
    out.reserve(positions.size());
    // With the factor P^T L L^T P of A: vol(P) = gp^T A^-1 g = gp . z for z = A^-1 g (once), and
    // cut = vol(P) - gp^T A^-1 gp = vol(P) - |L^-1 P gp|^2, one triangular solve per position.
    Eigen::VectorXd gp = Eigen::VectorXd::Zero(m_);
    const Eigen::VectorXd z = factor_ok_ ? solveA(g_total_) : Eigen::VectorXd();
    Eigen::VectorXd t(m_);
    std::size_t done = 0;
    for (int pos : positions) {
      for (; done < static_cast<std::size_t>(pos); ++done) {
        const int p = order[done];
        if (p < m_) gp += a_.col(p);
        else gp += b_.col(p - m_);
      }
      double cut, vp;
      if (factor_ok_) {
        t.noalias() = llt_.permutationP() * gp;
        llt_.matrixL().solveInPlace(t);
        vp = gp.dot(z);
        cut = vp - t.squaredNorm();
      } else {
        const Eigen::VectorXd y = solveA(gp);
        cut = y.dot(g_total_ - gp);
        vp = y.dot(g_total_);
      }
      const double vq = vol_total_ - vp;
      out.push_back(vp > 0 && vq > 0 ? std::max(0.0, cut) / vp + std::max(0.0, cut) / vq : 2.0);
    }
    return out;
  }

 private:
  /// sweepNcut of an exact block (W-hat = A): the cut grows by the affinities of each added point
  /// to the rest and shrinks by those to P, one pass over A for all positions.
  std::vector<double> sweepExact(const std::vector<int>& order, const std::vector<int>& positions) const {
    std::vector<double> out;
    out.reserve(positions.size());
    std::vector<char> in_p(static_cast<std::size_t>(m_), 0);
    double cut = 0, vp = 0;
    std::size_t done = 0;
    for (int pos : positions) {
      for (; done < static_cast<std::size_t>(pos); ++done) {
        const int p = order[done];
        double to_p = 0, self = 0;
        for (SpMat::InnerIterator it(a_, p); it; ++it) {
          if (it.row() == p) self = it.value();
          else if (in_p[it.row()]) to_p += it.value();
        }
        cut += (g_total_[p] - self - to_p) - to_p;
        vp += g_total_[p];
        in_p[p] = 1;
      }
      const double vq = vol_total_ - vp;
      out.push_back(vp > 0 && vq > 0 ? std::max(0.0, cut) / vp + std::max(0.0, cut) / vq : 2.0);
    }
    return out;
  }

  void factorA() {
    // A is positive definite in theory (a product of positive definite kernels); a ridge is
    // added only when the factorisation says otherwise (near-duplicate samples, cutoff rounding).
    // The pattern never changes, so it is analysed once.
    const double ladder[] = {0, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1, 1, 10};
    SpMat areg = a_;
    std::vector<double*> diag(static_cast<std::size_t>(m_), nullptr);
    std::vector<double> base(static_cast<std::size_t>(m_), 0.0);
    for (int j = 0; j < m_; ++j) {
      diag[j] = &areg.coeffRef(j, j);
      base[j] = *diag[j];
    }
    llt_.analyzePattern(areg);
    for (double r : ladder) {
      for (int j = 0; j < m_; ++j) *diag[j] = base[j] + r;
      llt_.factorize(areg);
      ridge_ = r;
      factor_ok_ = llt_.info() == Eigen::Success;
      if (!factor_ok_) continue;
      // Column-major lower factor: each column starts with its diagonal entry.
      const SpMat& l = llt_.matrixL().nestedExpression();
      double minpiv = std::numeric_limits<double>::infinity();
      for (int j = 0; j < m_; ++j) {
        const double d = l.valuePtr()[l.outerIndexPtr()[j]];
        minpiv = std::min(minpiv, d * d);
      }
      if (minpiv >= kMinPivot) return;
    }
    if (factor_ok_) return;
    // Not even the largest ridge helped (cannot happen for the positive definite kernel, but a
    // caller may pass another one): fall back to a dense pseudo-inverse.
    const auto es = symmetricEigen(Eigen::MatrixXd(a_));
    const Eigen::VectorXd l = es.eigenvalues();
    const double tol = 1e-12 * std::max(1.0, l.cwiseAbs().maxCoeff());
    Eigen::VectorXd inv(l.size());
    for (Eigen::Index i = 0; i < l.size(); ++i) inv[i] = std::abs(l[i]) > tol ? 1.0 / l[i] : 0.0;
    dense_inverse_ = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    ridge_ = 0;
  }

  /// (A + r I)^-1 x: the sparse factor, or the dense pseudo-inverse if factorising failed.
  Eigen::VectorXd solveA(const Eigen::VectorXd& x) const {
    if (factor_ok_) return llt_.solve(x);
    return dense_inverse_ * x;
  }

  /// x -> diag(rows) x diag(cols), in place on the stored values.
  static void scale(SpMat& x, const Eigen::VectorXd& rows, const Eigen::VectorXd& cols) {
    for (int j = 0; j < x.outerSize(); ++j)
      for (SpMat::InnerIterator it(x, j); it; ++it) it.valueRef() *= rows[it.row()] * cols[j];
  }

  /// S for the dense path: literally A + A^-1/2 B B^T A^-1/2 when no ridge was needed.
  Spectrum denseSolve(int k) const {
    const Eigen::MatrixXd ab = Eigen::MatrixXd(abar_);
    Eigen::MatrixXd areg = ab;
    if (ridge_ > 0) areg.diagonal() += ridge_ * s_samples_.cwiseAbs2();  // D^-1/2 (A + r I) D^-1/2
    const auto ea = symmetricEigen(areg);
    const Eigen::VectorXd la = ea.eigenvalues();
    const double lmax = std::max(la.maxCoeff(), 1e-300);
    Eigen::VectorXd isq(la.size());
    for (Eigen::Index i = 0; i < la.size(); ++i) isq[i] = la[i] > 1e-12 * lmax ? 1.0 / std::sqrt(la[i]) : 0.0;
    const Eigen::MatrixXd r = ea.eigenvectors() * isq.asDiagonal() * ea.eigenvectors().transpose();  // A^-1/2
    const Eigen::MatrixXd bbt = Eigen::MatrixXd(SpMat(bbar_ * bbar_.transpose()));
    const Eigen::MatrixXd s = ridge_ > 0 ? Eigen::MatrixXd(r * (ab * ab + bbt) * r) : Eigen::MatrixXd(ab + r * bbt * r);
    const auto es = symmetricEigen(0.5 * (s + s.transpose()));
    Spectrum out;
    out.values.resize(k);
    Eigen::MatrixXd us(m_, k);
    for (int j = 0; j < k; ++j) {
      out.values[j] = es.eigenvalues()[m_ - 1 - j];
      us.col(j) = es.eigenvectors().col(m_ - 1 - j);
    }
    note_ = "dense m=" + std::to_string(m_);
    out.vectors = embed(r * us, out.values);
    return out;
  }

  /// Q Q^T of Q = P D^1/2 [Abar Bbar] (row i of the samples at P's position, scaled by 1 / s_i).
  /// H = [Abar Bbar] [Abar Bbar]^T is summed column by column: a column's rows ascend, so each
  /// product goes to one column of H's lower triangle, which stays in cache.
  Gram gramOfQ() const {
    Gram g;
    g.h = Eigen::MatrixXd::Zero(m_, m_);
    g.perm = &llt_.permutationP();
    g.inv_s = s_samples_.cwiseInverse();
    double* const hd = g.h.data();
    const std::size_t m = static_cast<std::size_t>(m_);
    auto add = [&](const SpMat& sparse) {
      SpMat compressed;
      if (!sparse.isCompressed()) compressed = sparse, compressed.makeCompressed();
      const SpMat& x = sparse.isCompressed() ? sparse : compressed;
      for (int j = 0; j < x.outerSize(); ++j) {
        const int begin = x.outerIndexPtr()[j], end = x.outerIndexPtr()[j + 1];
        const int* const rows = x.innerIndexPtr();
        const double* const values = x.valuePtr();
        for (int b = begin; b < end; ++b) {
          double* const column = hd + static_cast<std::size_t>(rows[b]) * m;
          const double vb = values[b];
          for (int a = b; a < end; ++a) column[rows[a]] += values[a] * vb;
        }
      }
    };
    add(abar_);
    add(bbar_);
    return g;
  }

  bool lanczos(int k, Spectrum& out) const {
    const int ncv = std::min(m_, std::max(2 * k + 1, k + 20));
    // Two ways to the leading eigenpairs of the pencil (A^2 + B B^T) x = l A x (normalised
    // blocks). When the samples lie far apart compared with the kernel (A has few non-zeros per
    // row, the usual Nystrom case) M = A^2 + B B^T is still sparse, and shift-invert about
    // 1 + 1e-3 separates the eigenvalues crowding below 1 in a few dozen steps. When they lie
    // densely (m close to n on a small cloud), factorising M fills in badly; then plain Lanczos
    // on C = L^-1 M L^-T with A's Cholesky factor (already there for the degrees), M only applied.
    const double per_row = static_cast<double>(a_.nonZeros()) / m_;
    if (!exact_ && !factor_ok_) return false;
    if (per_row <= kShiftInvertMaxPerRow && shiftInvert(k, ncv, out)) return true;
    const std::string form = std::string("lanczos m=") + std::to_string(m_) + " nnz/row=" +
                             std::to_string(static_cast<int>(per_row)) + (exact_ ? " exact" : "");
    // The two forms of PlainOperator: an exact block's Abar itself (its eigenvectors are the
    // block's), or the factored C with Q Q^T formed once (or Q itself beyond kGramMaxSamples).
    const SpMat& l = exact_ ? abar_ : llt_.matrixL().nestedExpression();
    Gram g;
    SpMat q;
    if (!exact_ && m_ <= kGramMaxSamples) {
      g = gramOfQ();
    } else if (!exact_) {
      // Q = P D^1/2 [Abar Bbar]: row i of the samples goes to P's position, scaled by 1 / s_i.
      std::vector<Triplet> tq;
      tq.reserve(static_cast<std::size_t>(abar_.nonZeros() + bbar_.nonZeros()));
      const auto& perm = llt_.permutationP().indices();
      for (int j = 0; j < abar_.outerSize(); ++j)
        for (SpMat::InnerIterator it(abar_, j); it; ++it) tq.emplace_back(perm[it.row()], j, it.value() / s_samples_[it.row()]);
      for (int j = 0; j < bbar_.outerSize(); ++j)
        for (SpMat::InnerIterator it(bbar_, j); it; ++it) tq.emplace_back(perm[it.row()], m_ + j, it.value() / s_samples_[it.row()]);
      q.resize(m_, m_ + static_cast<int>(bbar_.cols()));
      q.setFromTriplets(tq.begin(), tq.end());
    }
    auto makeOp = [&](const Eigen::VectorXd* y1) {
      if (exact_) return PlainOperator(l, nullptr, y1);
      return g.perm ? PlainOperator(l, g, y1) : PlainOperator(l, &q, y1);
    };
    // C's eigenpairs as the block's: as they are (exact), or x = F^-T y mapped back (finishPlain).
    auto finish = [&](const Spectra::SymEigsSolver<PlainOperator>& solver, Spectrum& s) {
      if (exact_) {
        s.values = solver.eigenvalues();
        s.vectors = solver.eigenvectors();
      } else {
        finishPlain(solver, s);
      }
    };
    // When the degrees are W-hat's own (no ridge, none clamped) the trivial eigenpair is exact:
    // v1 = D^1/2 1 / |D^1/2 1| with eigenvalue 1, in C's coordinates y1 = v1 (exact) or F^-1 v1
    // (samples' rows; Abar F^-T = F). Lanczos then runs on C - y1 y1^T for the other count - 1
    // pairs: the nearly double eigenvalue 1 of a nearly disconnected block, on which plain
    // Lanczos crawls, is gone.
    if (ridge_ == 0 && clamped_ == 0 && k >= 2) {
      const Spectrum trivial = trivialSpectrum(degrees_);
      Eigen::VectorXd y1 = trivial.vectors.col(0).head(m_);
      if (!exact_) {
        const ScaledCholesky bop(llt_, s_samples_);
        const Eigen::VectorXd v1 = y1;
        bop.lower_triangular_solve(v1.data(), y1.data());
      }
      const double len = exact_ ? 1.0 : y1.norm();
      if (len > 0 && std::isfinite(len)) {
        if (!exact_) y1 /= len;
        const int kd = k - 1;
        const int ncvd = std::min(m_, std::max(2 * kd + 1, kd + 20));
        PlainOperator dop = makeOp(&y1);
        Spectra::SymEigsSolver<PlainOperator> solver(dop, kd, ncvd);
        // An exact block may start from the parent's Fiedler vector on it, without its trivial part.
        Eigen::VectorXd x0;
        if (exact_ && kd == 1 && start_.size() == m_) {
          x0 = start_.cwiseProduct(degrees_.cwiseSqrt());
          x0 -= y1.dot(x0) * y1;
          if (!(x0.norm() > 1e-8 * std::max(1.0, start_.norm())) || !x0.allFinite()) x0.resize(0);
        }
        // The trivial pair must be the largest; otherwise (an indefinite approximation) solve as is.
        if (runSolver(solver, Spectra::SortRule::LargestAlge, kPlainMaxRestarts, x0.size() ? &x0 : nullptr) &&
            solver.eigenvalues()[0] < 1.0) {
          Spectrum rest;
          finish(solver, rest);
          out.values.resize(k);
          out.values[0] = 1.0;
          out.values.tail(kd) = rest.values;
          out.vectors.resize(static_cast<Eigen::Index>(points_.size()), k);
          out.vectors.col(0) = trivial.vectors.col(0);
          out.vectors.rightCols(kd) = rest.vectors;
          note_ = form + " deflated ops=" + std::to_string(solver.num_operations());
          return true;
        }
      }
    }
    // A nearly disconnected block has a nearly double eigenvalue 1, on which plain Lanczos
    // crawls; a few restarts decide, then shift-invert takes over.
    PlainOperator op = makeOp(nullptr);
    Spectra::SymEigsSolver<PlainOperator> solver(op, k, ncv);
    if (runSolver(solver, Spectra::SortRule::LargestAlge, kPlainMaxRestarts)) {
      finish(solver, out);
      note_ = form + " ops=" + std::to_string(solver.num_operations());
      return true;
    }
    return per_row > kShiftInvertMaxPerRow && shiftInvert(k, ncv, out);
  }

  /// Eigenpairs of a converged solver on C: x = F^-T y is A-orthonormal, V = [A x; B^T x] L^-1/2.
  void finishPlain(const Spectra::SymEigsSolver<PlainOperator>& solver, Spectrum& out) const {
    const ScaledCholesky bop(llt_, s_samples_);
    out.values = solver.eigenvalues();
    Eigen::MatrixXd x = solver.eigenvectors();
    Eigen::VectorXd tmp(x.rows());
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      bop.upper_triangular_solve(x.col(j).data(), tmp.data());
      x.col(j) = tmp;
    }
    out.vectors = embed(x, out.values);
  }

  bool shiftInvert(int k, int ncv, Spectrum& out) const {
    const SpMat m = SpMat(abar_ * abar_) + SpMat(bbar_ * bbar_.transpose());
    SpMat breg = abar_;
    if (ridge_ > 0)
      for (int i = 0; i < m_; ++i) breg.coeffRef(i, i) += ridge_ * s_samples_[i] * s_samples_[i];
    PencilShiftInvert op(m, breg);
    Spectra::SparseSymMatProd<double> bop(breg);
    Spectra::SymGEigsShiftSolver<PencilShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
        solver(op, bop, k, ncv, 1.0 + 1e-3);
    if (!op.ok() || !runSolver(solver, Spectra::SortRule::LargestMagn)) return false;
    sortDescending(solver.eigenvalues(), solver.eigenvectors(), out);
    out.vectors = embed(out.vectors, out.values);
    note_ = "shift-invert lanczos m=" + std::to_string(m_) + " ops=" + std::to_string(solver.num_operations());
    return true;
  }

  /// V = [A; B^T] t L^-1/2 for t = A^-1/2 U_S.
  Eigen::MatrixXd embed(const Eigen::MatrixXd& t, const Eigen::VectorXd& values) const {
    Eigen::VectorXd isl(values.size());
    for (Eigen::Index j = 0; j < values.size(); ++j) isl[j] = values[j] > 1e-12 ? 1.0 / std::sqrt(values[j]) : 0.0;
    const Eigen::MatrixXd ts = t * isl.asDiagonal();
    Eigen::MatrixXd v(static_cast<Eigen::Index>(points_.size()), values.size());
    v.topRows(m_) = abar_ * ts;
    if (bbar_.cols() > 0) v.bottomRows(bbar_.cols()) = bbar_.transpose() * ts;
    return v;
  }

  int m_;
  SpMat a_, b_, abar_, bbar_;
  EigenSolver solver_;
  int dense_limit_;
  double ridge_ = 0, vol_total_ = 0;
  bool factor_ok_ = false;
  /// Every point is a sample: W-hat = A exactly and A is never factorised (factor_ok_ false).
  bool exact_ = false;
  Eigen::MatrixXd dense_inverse_;  ///< pseudo-inverse of A + r I, only when the factorisation failed
  int clamped_ = 0;
  Eigen::VectorXd g_total_, s_samples_;
  Eigen::SimplicialLLT<SpMat> llt_;
};

}  // namespace

std::vector<int> selectSamples(const Features& f, int m, Sampling sampling, std::uint64_t seed) {
  if (f.empty() || m <= 0) return {};
  if (static_cast<std::size_t>(m) >= f.size()) {
    std::vector<int> all(f.size());
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  switch (sampling) {
    case Sampling::FarthestPoint: return farthestPoint(f, m, seed);
    case Sampling::Stratified: return stratified(f, m, seed);
    case Sampling::Uniform: break;
  }
  return uniform(f.size(), m, seed);
}

int nystromSampleCount(const Block& b) {
  const auto* nb = dynamic_cast<const NystromBlock*>(&b);
  return nb ? nb->samples() : 0;
}

namespace {

/// Affinities of every point of `f` to the samples within the kernel support (sample ids, not
/// feature indices), unsorted: the blocks (union-find roots are the smallest sample) and the
/// matrices built from the triplets do not depend on the order.
AffinityLists kernelLists(const Features& f, const KernelParams& kp, const std::vector<int>& samples,
                          const std::vector<int>& sample_id) {
  const std::size_t n = f.size();
  const Kernel kernel(f, kp);
  const float radius = std::max(kernel.radius(), 1e-4f);
  const Cloud::Ptr pos = f.positions();
  const CellIndex grid(*pos, samples, radius);
  AffinityLists lists(n);
#pragma omp parallel for schedule(dynamic, 512) if (n >= kParallelMinPoints)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
    auto& l = lists[i];
    l.reserve(64);
    grid.forRadius(f.xyz[i], radius, [&](int j) {
      const double w = kernel(static_cast<int>(i), j);
      if (w >= kMinAffinity || j == i) l.emplace_back(sample_id[j], w);
    });
  }
  return lists;
}

/// Blocks of the Nystrom graph from every point's affinities to the samples.
void assemble(NystromGraph& g, const AffinityLists& lists, const std::vector<int>& sample_id, const NystromOptions& o) {
  const std::size_t n = lists.size();
  const int m = static_cast<int>(g.samples.size());
  // Samples sharing a point are coupled through B B^T: union them into blocks.
  std::vector<int> parent(static_cast<std::size_t>(m));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& l : lists)
    for (std::size_t t = 1; t < l.size(); ++t) {
      const int a = find(l[0].first), b = find(l[t].first);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> block_of_root(static_cast<std::size_t>(m), -1);
  std::vector<std::vector<int>> block_samples, block_rest;
  for (std::size_t i = 0; i < n; ++i) {
    if (lists[i].empty()) {
      g.uncovered.push_back(static_cast<int>(i));
      continue;
    }
    const int r = find(lists[i][0].first);
    if (block_of_root[r] < 0) {
      block_of_root[r] = static_cast<int>(block_samples.size());
      block_samples.emplace_back();
      block_rest.emplace_back();
    }
    (sample_id[i] >= 0 ? block_samples : block_rest)[block_of_root[r]].push_back(static_cast<int>(i));
  }

  std::vector<int> local(static_cast<std::size_t>(m), -1);
  for (std::size_t b = 0; b < block_samples.size(); ++b) {
    const auto& bs = block_samples[b];
    const auto& br = block_rest[b];
    const int mb = static_cast<int>(bs.size());
    for (int s = 0; s < mb; ++s) local[sample_id[bs[s]]] = s;
    std::vector<Triplet> ta, tb;
    for (int s = 0; s < mb; ++s)
      for (const auto& [j, w] : lists[bs[s]]) ta.emplace_back(s, local[j], w);
    for (std::size_t r = 0; r < br.size(); ++r)
      for (const auto& [j, w] : lists[br[r]]) tb.emplace_back(local[j], static_cast<int>(r), w);
    SpMat a(mb, mb), bm(mb, static_cast<int>(br.size()));
    a.setFromTriplets(ta.begin(), ta.end());
    bm.setFromTriplets(tb.begin(), tb.end());
    std::vector<int> pts = bs;
    pts.insert(pts.end(), br.begin(), br.end());
    auto block = std::make_unique<NystromBlock>(std::move(pts), mb, std::move(a), std::move(bm), o.solver, o.dense_limit);
    g.ridge = std::max(g.ridge, block->ridge());
    g.blocks.push_back(std::move(block));
  }
}

}  // namespace

NystromGraph buildNystrom(const Features& f, const KernelParams& kp, const NystromOptions& o) {
  NystromGraph g;
  const std::size_t n = f.size();
  if (n == 0) return g;
  g.samples = selectSamples(f, std::max(1, o.samples), o.sampling, o.seed);
  const int m = static_cast<int>(g.samples.size());
  std::vector<int> sample_id(n, -1);
  for (int s = 0; s < m; ++s) sample_id[g.samples[s]] = s;
  assemble(g, kernelLists(f, kp, g.samples, sample_id), sample_id, o);
  return g;
}

AffinityLists exactAffinityLists(const Features& f, const KernelParams& kp) {
  std::vector<int> all(f.size());
  std::iota(all.begin(), all.end(), 0);
  return kernelLists(f, kp, all, all);
}

AffinityLists restrictAffinityLists(const AffinityLists& lists, const std::vector<int>& subset) {
  std::vector<int> local(lists.size(), -1);
  for (std::size_t i = 0; i < subset.size(); ++i) local[subset[i]] = static_cast<int>(i);
  AffinityLists out(subset.size());
  for (std::size_t i = 0; i < subset.size(); ++i) {
    const auto& from = lists[subset[i]];
    auto& to = out[i];
    to.reserve(from.size());
    for (const auto& [j, w] : from)
      if (local[j] >= 0) to.emplace_back(local[j], w);
  }
  return out;
}

NystromGraph buildExactNystrom(const AffinityLists& lists, const NystromOptions& o) {
  NystromGraph g;
  if (lists.empty()) return g;
  g.samples.resize(lists.size());
  std::iota(g.samples.begin(), g.samples.end(), 0);
  assemble(g, lists, g.samples, o);
  return g;
}

}  // namespace rasor::spectral
