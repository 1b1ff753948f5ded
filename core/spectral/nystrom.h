#pragma once
/// The Nystrom approximation of normalised-cut spectral clustering (Fowlkes, Belongie, Chung and
/// Malik, "Spectral grouping using the Nystrom method", PAMI 2004; thesis Algorithm 2.3).
///
/// With m samples the affinity is W = [A B; B^T C] (A m x m, B m x (n-m)); Nystrom replaces the
/// unknown C by B^T A^-1 B. Degrees of that W-hat come from A 1 + B 1 and B^T 1 + B^T A^-1 (B 1)
/// without forming C; A and B are normalised by them, and the one-shot orthogonalisation
/// S = A + A^-1/2 B B^T A^-1/2 = U_S L_S U_S^T gives orthonormal eigenvectors
/// V = [A; B^T] A^-1/2 U_S L_S^-1/2 of the normalised W-hat.
///
/// Two implementation choices keep 1000+ samples cheap on a CPU:
/// - The affinity is exactly 0 beyond KernelParams::cutoff, so A and B are sparse and W-hat is
///   block diagonal over the connected groups of samples; every block is solved on its own
///   (its spectrum is part of the whole one) and disconnected objects never share eigenvectors.
/// - A block with many samples never forms A^-1/2: the leading eigenpairs of S are those of the
///   pencil (A^2 + B B^T) x = l A x (x = A^-1/2 u), which Spectra's Lanczos solver handles
///   with a sparse Cholesky factor of A. Small blocks (and tests) form S densely as written.
/// - A block whose points are all samples (B empty: small parts at the sample density) is exact,
///   W-hat = A: its eigenpairs and Ncut values come from A alone and it is never factorised.
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "core/spectral/affinity.h"
#include "core/spectral/block.h"

namespace rasor::spectral {

enum class Sampling {
  FarthestPoint,  ///< farthest-point order from a seeded start: covers the scene, samples stay apart
  Stratified,     ///< one seeded random point per cell of a grid sized for about m cells
  Uniform         ///< m distinct points uniformly at random
};

enum class EigenSolver {
  Auto,   ///< dense for small blocks, Lanczos otherwise
  Dense,  ///< always S = A + A^-1/2 B B^T A^-1/2 and a full eigendecomposition
  Lanczos ///< always the sparse pencil (falls back to dense when the block is too small)
};

struct NystromOptions {
  int samples = 1000;  ///< m; clamped to the number of points
  Sampling sampling = Sampling::FarthestPoint;
  std::uint64_t seed = 1;
  EigenSolver solver = EigenSolver::Auto;
  /// Auto: blocks with at most this many samples are solved densely (two full m x m
  /// eigendecompositions: at m = 100 several times the deflated Lanczos run's cost)
  int dense_limit = 48;
};

/// Sample indices (ascending) into `f`: min(m, n) distinct points. Deterministic per seed.
std::vector<int> selectSamples(const Features& f, int m, Sampling sampling, std::uint64_t seed);

/// The Nystrom-approximated affinity of one feature set, split into its connected blocks.
struct NystromGraph {
  std::vector<int> samples;                    ///< feature indices of the samples, ascending
  /// Blocks ordered by their smallest point index. Each block lists its samples first (in
  /// ascending order), then its other points (ascending).
  std::vector<std::unique_ptr<Block>> blocks;
  std::vector<int> uncovered;                  ///< points with no sample within the kernel support
  double ridge = 0;  ///< largest diagonal regularisation any block's A needed (0 = none)
};

/// Builds A and B from `kernel` on the samples chosen by `options` and prepares every block.
/// Eigenpairs are computed on demand by Block::leading.
NystromGraph buildNystrom(const Features& f, const KernelParams& kernel, const NystromOptions& options);

/// Affinities of every point to the samples within the kernel support: (sample id, w) per point.
using AffinityLists = std::vector<std::vector<std::pair<int, double>>>;

/// The lists of `f` with every point a sample (ids = feature indices): what buildNystrom builds
/// when m >= n. The kernel depends on the pair of points only, so the lists of any subset are
/// these restricted to it (restrictAffinityLists) and need no kernel evaluations.
AffinityLists exactAffinityLists(const Features& f, const KernelParams& kernel);

/// `lists` (every point a sample) restricted to the points `subset` (ascending indices into
/// them), renumbered to positions in `subset`.
AffinityLists restrictAffinityLists(const AffinityLists& lists, const std::vector<int>& subset);

/// buildNystrom with every point a sample from the exact lists of the feature set: the same
/// graph as buildNystrom(f, kernel, {samples >= f.size()}) for lists = exactAffinityLists(f, kernel).
NystromGraph buildExactNystrom(const AffinityLists& lists, const NystromOptions& options);

/// Number of samples of a Nystrom block (its first points); 0 for other block types.
int nystromSampleCount(const Block& b);

}  // namespace rasor::spectral
