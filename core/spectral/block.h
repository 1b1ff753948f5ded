#pragma once
/// The common view of an affinity graph that spectral clustering needs, one connected block at
/// a time: degrees, the leading eigenpairs of the normalised affinity, and normalised-cut values.
/// Both the Nystrom approximation and the exact sparse kNN graph provide it.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace rasor::spectral {

/// Leading eigenpairs of D^-1/2 W D^-1/2 of one block.
struct Spectrum {
  Eigen::VectorXd values;   ///< descending; the first is 1 for a connected block
  Eigen::MatrixXd vectors;  ///< block points x values.size(), orthonormal columns
};

/// Largest block (points or samples) that may fall back to a dense eigendecomposition when
/// the Lanczos solvers fail; larger ones return only the trivial eigenpair rather than build a
/// big dense matrix.
constexpr int kDenseFallbackMax = 1500;

/// The trivial leading eigenpair (1, D^1/2 1 / |D^1/2 1|) of a connected block with degrees d.
inline Spectrum trivialSpectrum(const Eigen::VectorXd& degrees) {
  Spectrum s;
  s.values = Eigen::VectorXd::Ones(1);
  s.vectors = degrees.cwiseMax(0.0).cwiseSqrt();
  const double len = s.vectors.norm();
  if (len > 0) s.vectors /= len;
  return s;
}

/// One connected block of an affinity graph W: no point of it has an affinity to a point
/// outside, so the block's spectrum is part of the whole graph's and blocks can be solved alone.
class Block {
 public:
  virtual ~Block() = default;
  /// Indices (into the clustered feature set) of the block's points; every per-point vector of
  /// the block uses this order.
  const std::vector<int>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  /// Degrees d_i = sum_j W_ij.
  const Eigen::VectorXd& degrees() const { return degrees_; }
  /// The `count` largest eigenpairs of the normalised affinity (fewer when the block is smaller).
  virtual Spectrum leading(int count) const = 0;
  /// Ncut(P, Q) = cut/vol(P) + cut/vol(Q) for every prefix P = order[0 .. positions[t]) of the
  /// block-local permutation `order` and Q = the rest; positions must lie in [1, size()).
  virtual std::vector<double> sweepNcut(const std::vector<int>& order, const std::vector<int>& positions) const = 0;
  /// A guess y (generalised coordinates, one value per point) of the second eigenvector for
  /// leading(2): the exact Nystrom block starts its deflated Lanczos run from D^1/2 y (less its
  /// trivial part) instead of Spectra's fixed random vector; other blocks ignore it.
  void setStart(Eigen::VectorXd y) { start_ = std::move(y); }
  /// How the last eigen-solve went (solver, iterations, fallbacks), for diagnostics.
  const std::string& note() const { return note_; }

 protected:
  std::vector<int> points_;
  Eigen::VectorXd degrees_;
  mutable std::string note_;
  Eigen::VectorXd start_;
};

}  // namespace rasor::spectral
