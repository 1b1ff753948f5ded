#pragma once
/// Exact sparse affinity graph for spectral clustering: every point is joined to its k nearest
/// neighbours within the kernel support (the relation made symmetric, as the thesis' section
/// 2.3.1 describes), weighted with the same kernel as the Nystrom mode. The leading eigenpairs of
/// the normalised affinity D^-1/2 W D^-1/2 (i.e. the smallest of the normalised Laplacian
/// I - D^-1/2 W D^-1/2) come from Spectra's Lanczos solver in shift-invert mode, which converges
/// in a few dozen steps even though those eigenvalues crowd just below 1.
///
/// Unlike Nystrom nothing is approximated, so small objects keep their own eigenvectors; the
/// price is a sparse factorisation per block.
#include <memory>
#include <vector>

#include "core/spectral/affinity.h"
#include "core/spectral/block.h"

namespace rasor::spectral {

struct KnnGraphOptions {
  int neighbours = 10;    ///< k of the kNN relation (the point itself not counted)
  int dense_limit = 150;  ///< blocks with at most this many points use a dense eigensolver
};

struct KnnGraph {
  /// Connected blocks, ordered by their smallest point index; points ascending within a block.
  std::vector<std::unique_ptr<Block>> blocks;
  std::vector<int> isolated;  ///< points without any neighbour within the kernel support
  std::size_t edges = 0;      ///< undirected edges
};

KnnGraph buildKnnGraph(const Features& f, const KernelParams& kernel, const KnnGraphOptions& options);

}  // namespace rasor::spectral
