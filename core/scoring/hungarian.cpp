#include "core/scoring/hungarian.h"

#include <limits>
#include <string>

#include "core/common/error.h"

namespace rasor {
namespace {

/// Shortest augmenting path variant with row/column potentials; requires n <= m.
/// `cost(r, c)` is the cost of assigning row r to column c. Returns the column of each row.
template <typename Cost>
std::vector<int> solve(std::size_t n, std::size_t m, Cost cost) {
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based with a virtual column 0 that holds the row being inserted.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<std::size_t> row_of(m + 1, 0), way(m + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    row_of[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const std::size_t i0 = row_of[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[j0] != 0);
    do {  // flip the augmenting path
      const std::size_t j1 = way[j0];
      row_of[j0] = row_of[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (std::size_t j = 1; j <= m; ++j)
    if (row_of[j] != 0) col_of_row[row_of[j] - 1] = static_cast<int>(j - 1);
  return col_of_row;
}

}  // namespace

std::vector<int> minCostAssignment(const std::vector<double>& costs, std::size_t rows, std::size_t cols) {
  if (costs.size() != rows * cols)
    throw Error("", "assignment", "cost matrix has " + std::to_string(costs.size()) + " entries for " +
                                      std::to_string(rows) + " x " + std::to_string(cols));
  if (rows == 0 || cols == 0) return std::vector<int>(rows, -1);
  if (rows <= cols) return solve(rows, cols, [&](std::size_t r, std::size_t c) { return costs[r * cols + c]; });
  // More rows than columns: solve the transposed problem and invert the mapping.
  const auto row_of_col = solve(cols, rows, [&](std::size_t c, std::size_t r) { return costs[r * cols + c]; });
  std::vector<int> col_of_row(rows, -1);
  for (std::size_t c = 0; c < cols; ++c)
    if (row_of_col[c] >= 0) col_of_row[static_cast<std::size_t>(row_of_col[c])] = static_cast<int>(c);
  return col_of_row;
}

std::vector<int> maxWeightAssignment(const std::vector<double>& weights, std::size_t rows, std::size_t cols) {
  std::vector<double> costs(weights.size());
  for (std::size_t k = 0; k < weights.size(); ++k) costs[k] = -weights[k];
  return minCostAssignment(costs, rows, cols);
}

}  // namespace rasor
