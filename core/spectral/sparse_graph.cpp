#include "core/spectral/sparse_graph.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Spectra/SymEigsShiftSolver.h>
#include <algorithm>
#include <numeric>

#include "core/geometry/cell_index.h"
#include "core/spectral/dense_eigen.h"
#include "core/spectral/threads.h"

namespace rasor::spectral {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

/// y = (N - sigma I)^-1 x for the normalised affinity N, through an LDL^T factor of the
/// positive definite sigma I - N (sigma is chosen above N's largest eigenvalue, 1).
class ShiftInvertOp {
 public:
  using Scalar = double;
  explicit ShiftInvertOp(const SpMat& n) : n_(n) {}
  Eigen::Index rows() const { return n_.rows(); }
  Eigen::Index cols() const { return n_.cols(); }
  void set_shift(const Scalar& sigma) {
    SpMat eye(n_.rows(), n_.cols());
    eye.setIdentity();
    ldlt_.compute(SpMat(sigma * eye - n_));
    ok_ = ldlt_.info() == Eigen::Success;
  }
  void perform_op(const Scalar* x_in, Scalar* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, n_.rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, n_.rows());
    y = -ldlt_.solve(x);
  }
  bool ok() const { return ok_; }

 private:
  const SpMat& n_;
  Eigen::SimplicialLDLT<SpMat> ldlt_;
  bool ok_ = false;
};

class KnnBlock : public Block {
 public:
  KnnBlock(std::vector<int> points, SpMat w, int dense_limit) : w_(std::move(w)), dense_limit_(dense_limit) {
    const SerialEigenScope serial;
    points_ = std::move(points);
    degrees_ = w_ * Eigen::VectorXd::Ones(w_.cols());
    for (Eigen::Index i = 0; i < degrees_.size(); ++i) degrees_[i] = std::max(degrees_[i], 1e-300);
    const Eigen::VectorXd s = degrees_.cwiseSqrt().cwiseInverse();
    normalised_ = s.asDiagonal() * w_ * s.asDiagonal();
    vol_ = degrees_.sum();
  }

  Spectrum leading(int count) const override {
    const SerialEigenScope serial;
    const Eigen::Index n = w_.rows();
    const int k = static_cast<int>(std::clamp<Eigen::Index>(count, 1, n));
    if (n > dense_limit_ && n > 2 * k + 2) {
      ShiftInvertOp op(normalised_);
      const int ncv = static_cast<int>(std::min<Eigen::Index>(n, std::max(2 * k + 1, k + 20)));
      Spectra::SymEigsShiftSolver<ShiftInvertOp> solver(op, k, ncv, 1.0 + 1e-3);
      bool ok = op.ok();
      if (ok) {
        try {
          solver.init();
          solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
        } catch (const std::exception&) {
          ok = false;  // NaN in Spectra's tridiagonal step: fall back to the dense solver
        }
      }
      if (ok && solver.info() == Spectra::CompInfo::Successful && solver.eigenvalues().allFinite()) {
        {
          Spectrum out;
          // Eigenvalues closest to the shift, i.e. the largest; sort them descending.
          const Eigen::VectorXd v = solver.eigenvalues();
          std::vector<int> idx(static_cast<std::size_t>(v.size()));
          std::iota(idx.begin(), idx.end(), 0);
          std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return v[a] > v[b]; });
          out.values.resize(v.size());
          out.vectors.resize(n, v.size());
          for (std::size_t j = 0; j < idx.size(); ++j) {
            out.values[j] = v[idx[j]];
            out.vectors.col(j) = solver.eigenvectors().col(idx[j]);
          }
          note_ = "shift-invert lanczos n=" + std::to_string(n) + " ops=" + std::to_string(solver.num_operations());
          return out;
        }
      }
    }
    if (n > dense_limit_ && n > kDenseFallbackMax) {
      note_ = "eigensolver failed, n=" + std::to_string(n);
      return trivialSpectrum(degrees_);
    }
    const auto es = symmetricEigen(Eigen::MatrixXd(normalised_));
    Spectrum out;
    out.values.resize(k);
    out.vectors.resize(n, k);
    for (int j = 0; j < k; ++j) {
      out.values[j] = es.eigenvalues()[n - 1 - j];
      out.vectors.col(j) = es.eigenvectors().col(n - 1 - j);
    }
    note_ = "dense n=" + std::to_string(n);
    return out;
  }

  std::vector<double> sweepNcut(const std::vector<int>& order, const std::vector<int>& positions) const override {
    std::vector<char> in_p(static_cast<std::size_t>(w_.rows()), 0);
    std::vector<double> out;
    out.reserve(positions.size());
    double cut = 0, vp = 0;
    std::size_t done = 0;
    for (int pos : positions) {
      for (; done < static_cast<std::size_t>(pos); ++done) {
        const int i = order[done];
        // Moving i into P: its edges to Q become cut, its edges to P stop being cut.
        for (SpMat::InnerIterator it(w_, i); it; ++it) {
          if (it.index() == i) continue;
          cut += in_p[it.index()] ? -it.value() : it.value();
        }
        in_p[i] = 1;
        vp += degrees_[i];
      }
      const double vq = vol_ - vp;
      out.push_back(vp > 0 && vq > 0 ? std::max(0.0, cut) / vp + std::max(0.0, cut) / vq : 2.0);
    }
    return out;
  }

 private:
  SpMat w_, normalised_;
  int dense_limit_;
  double vol_ = 0;
};

}  // namespace

KnnGraph buildKnnGraph(const Features& f, const KernelParams& kp, const KnnGraphOptions& o) {
  KnnGraph g;
  const std::size_t n = f.size();
  if (n == 0) return g;
  const Kernel kernel(f, kp);
  const float radius = std::max(kernel.radius(), 1e-4f);
  const Cloud::Ptr pos = f.positions();
  const CellIndex grid(*pos, {}, radius);
  const int k = std::max(1, o.neighbours);
  std::vector<std::vector<int>> nn(n);
#pragma omp parallel for schedule(dynamic, 512)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
    std::vector<std::pair<float, int>> cand;
    grid.forRadius(f.xyz[i], radius, [&](int j) {
      if (j != i) cand.emplace_back((f.xyz[j] - f.xyz[i]).squaredNorm(), j);
    });
    const std::size_t keep = std::min<std::size_t>(cand.size(), static_cast<std::size_t>(k));
    std::partial_sort(cand.begin(), cand.begin() + keep, cand.end());
    // Edges whose colour or orientation factor makes them negligible would only glue blocks
    // together with nearly-zero weight (and a nearly repeated eigenvalue 1).
    for (std::size_t t = 0; t < keep; ++t)
      if (kernel(static_cast<int>(i), cand[t].second) >= 1e-9) nn[i].push_back(cand[t].second);
  }
  // Symmetric kNN relation: an edge when either point lists the other.
  std::vector<std::vector<int>> adj(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int j : nn[i]) {
      adj[i].push_back(j);
      adj[j].push_back(static_cast<int>(i));
    }
  std::vector<int> block_of(n, -1), queue;
  std::vector<std::vector<int>> members;
  for (std::size_t i = 0; i < n; ++i) {
    auto& a = adj[i];
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    g.edges += a.size();
  }
  g.edges /= 2;
  for (std::size_t s = 0; s < n; ++s) {
    if (block_of[s] >= 0) continue;
    if (adj[s].empty()) {
      g.isolated.push_back(static_cast<int>(s));
      continue;
    }
    const int b = static_cast<int>(members.size());
    queue.assign(1, static_cast<int>(s));
    block_of[s] = b;
    for (std::size_t h = 0; h < queue.size(); ++h)
      for (int j : adj[queue[h]])
        if (block_of[j] < 0) {
          block_of[j] = b;
          queue.push_back(j);
        }
    std::sort(queue.begin(), queue.end());
    members.push_back(queue);
  }
  std::vector<int> local(n, -1);
  for (auto& pts : members) {
    for (std::size_t t = 0; t < pts.size(); ++t) local[pts[t]] = static_cast<int>(t);
    std::vector<Triplet> trip;
    for (std::size_t t = 0; t < pts.size(); ++t) {
      trip.emplace_back(static_cast<int>(t), static_cast<int>(t), 0.0);  // keeps the diagonal structural
      for (int j : adj[pts[t]]) trip.emplace_back(static_cast<int>(t), local[j], kernel(pts[t], j));
    }
    SpMat w(static_cast<int>(pts.size()), static_cast<int>(pts.size()));
    w.setFromTriplets(trip.begin(), trip.end());
    g.blocks.push_back(std::make_unique<KnnBlock>(pts, std::move(w), o.dense_limit));
  }
  return g;
}

}  // namespace rasor::spectral
