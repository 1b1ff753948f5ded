#include "core/spectral/kmeans.h"

#include <algorithm>
#include <limits>

#include "core/spectral/random.h"
#include "core/spectral/threads.h"

namespace rasor::spectral {

namespace {

/// k-means++: the first centre uniformly, each further one with probability proportional to the
/// squared distance to the nearest centre chosen so far.
Eigen::MatrixXd seedPlusPlus(const Eigen::MatrixXd& x, int k, SplitMix& rng) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd c(k, x.cols());
  c.row(0) = x.row(static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n))));
  Eigen::VectorXd d2 = (x.rowwise() - c.row(0)).rowwise().squaredNorm();
  for (int j = 1; j < k; ++j) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double r = rng.uniform() * total;
      for (pick = 0; pick < n - 1; ++pick) {
        r -= d2[pick];
        if (r < 0) break;
      }
    } else {
      pick = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
    }
    c.row(j) = x.row(pick);
    d2 = d2.cwiseMin((x.rowwise() - c.row(j)).rowwise().squaredNorm());
  }
  return c;
}

KMeansResult lloyd(const Eigen::MatrixXd& x, Eigen::MatrixXd c, int max_iterations) {
  const Eigen::Index n = x.rows(), k = c.rows();
  KMeansResult r;
  r.labels.assign(static_cast<std::size_t>(n), -1);
  Eigen::VectorXd dist(n);
  for (int it = 0; it < max_iterations; ++it) {
    bool changed = false;
    // Squared distances through |x|^2 - 2 x.c + |c|^2 would be faster but lose the exact ties
    // that keep results identical across builds; d is small (<= ~30), so compute them directly.
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < k; ++j) {
        const double d = (x.row(i) - c.row(j)).squaredNorm();
        if (d < bd) {
          bd = d;
          best = static_cast<int>(j);
        }
      }
      dist[i] = bd;
      if (r.labels[i] != best) {
        r.labels[i] = best;
        changed = true;
      }
    }
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, x.cols());
    std::vector<int> count(static_cast<std::size_t>(k), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.row(r.labels[i]) += x.row(i);
      ++count[r.labels[i]];
    }
    for (Eigen::Index j = 0; j < k; ++j) {
      if (count[j] > 0) {
        c.row(j) = sum.row(j) / count[j];
        continue;
      }
      // Empty cluster: take over the worst-served row.
      Eigen::Index far = 0;
      dist.maxCoeff(&far);
      c.row(j) = x.row(far);
      dist[far] = 0;
      r.labels[far] = static_cast<int>(j);
      changed = true;
    }
    if (!changed) break;
  }
  r.inertia = 0;
  for (Eigen::Index i = 0; i < n; ++i) r.inertia += (x.row(i) - c.row(r.labels[i])).squaredNorm();
  r.centres = std::move(c);
  return r;
}

}  // namespace

KMeansResult kmeans(const Eigen::MatrixXd& x, const KMeansOptions& o) {
  const SerialEigenScope serial;
  KMeansResult best;
  const Eigen::Index n = x.rows();
  if (n == 0) return best;
  const int k = static_cast<int>(std::clamp<Eigen::Index>(o.k, 1, n));
  best.inertia = std::numeric_limits<double>::infinity();
  const int restarts = std::max(1, o.restarts);
  for (int r = 0; r < restarts; ++r) {
    SplitMix rng(deriveSeed(o.seed, static_cast<std::uint64_t>(r)));
    KMeansResult cur = lloyd(x, seedPlusPlus(x, k, rng), std::max(1, o.max_iterations));
    if (cur.inertia < best.inertia) best = std::move(cur);
  }
  // Number clusters by first appearance so equal partitions give equal labels.
  std::vector<int> remap(static_cast<std::size_t>(k), -1);
  int next = 0;
  for (int& l : best.labels) {
    if (remap[l] < 0) remap[l] = next++;
    l = remap[l];
  }
  Eigen::MatrixXd centres = Eigen::MatrixXd::Zero(next, x.cols());
  for (int j = 0; j < k; ++j)
    if (remap[j] >= 0) centres.row(remap[j]) = best.centres.row(j);
  best.centres = std::move(centres);
  return best;
}

}  // namespace rasor::spectral
