#pragma once
/// Optimal assignment (Hungarian / Kuhn-Munkres with potentials), used to match ground-truth
/// objects to predicted segments. O(n^2 m) for an n x m matrix with n <= m; the matrices seen in
/// scoring are a few dozen rows, so this costs microseconds.
#include <cstddef>
#include <vector>

namespace rasor {

/// Assignment of rows to columns of a rows x cols weight matrix (row-major, `weights[r * cols + c]`)
/// that maximises the total weight. Every row gets a distinct column when rows <= cols, otherwise
/// every column gets a distinct row; the others get -1. Returns the column of each row (or -1).
/// Weights must be finite. Throws rasor::Error when weights.size() != rows * cols.
std::vector<int> maxWeightAssignment(const std::vector<double>& weights, std::size_t rows, std::size_t cols);

/// Same, minimising the total cost.
std::vector<int> minCostAssignment(const std::vector<double>& costs, std::size_t rows, std::size_t cols);

}  // namespace rasor
