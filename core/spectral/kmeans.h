#pragma once
/// k-means (Lloyd) with k-means++ seeding and restarts, for the rows of a spectral embedding.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace rasor::spectral {

struct KMeansOptions {
  int k = 2;
  int restarts = 5;        ///< independent k-means++ seedings; the lowest inertia wins
  int max_iterations = 100;
  std::uint64_t seed = 1;  ///< same seed, same labels
};

struct KMeansResult {
  std::vector<int> labels;  ///< cluster 0..k-1 per row, clusters numbered by their first row
  Eigen::MatrixXd centres;  ///< k x d, in the numbering of `labels`
  double inertia = 0;       ///< sum of squared distances to the assigned centre
};

/// Clusters the rows of `x` (n x d). k is clamped to [1, n]; n == 0 gives empty labels. A cluster
/// that runs empty during the Lloyd iterations is re-seeded with the row farthest from its
/// centre. Deterministic for a given seed (ties go to the lower index).
KMeansResult kmeans(const Eigen::MatrixXd& x, const KMeansOptions& options);

}  // namespace rasor::spectral
