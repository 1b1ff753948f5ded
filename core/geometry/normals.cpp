#include "core/geometry/normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/cell_index.h"

namespace rasor {

std::vector<Eigen::Vector3f> estimateNormalsKnn(const Cloud& cloud, int k, float cell, const std::vector<int>* only) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> normals(cloud.size(), Eigen::Vector3f::Constant(nan));
  const CellIndex grid(cloud, {}, cell);
  if (grid.empty()) return normals;
  k = std::max(3, k);
  std::vector<char> wanted;
  if (only) {
    wanted.assign(cloud.size(), 0);
    for (int i : *only)
      if (i >= 0 && static_cast<std::size_t>(i) < cloud.size()) wanted[static_cast<std::size_t>(i)] = 1;
  }
  // Coordinates in cell order, one array per axis: a neighbourhood is then a few contiguous
  // runs (one per neighbouring row) whose distances vectorise.
  const std::vector<int>& order = grid.cellOrder();
  const std::size_t n = order.size();
  std::vector<float> X(n), Y(n), Z(n);
  for (std::size_t q = 0; q < n; ++q) {
    const auto& pt = cloud.points[order[q]];
    X[q] = pt.x, Y[q] = pt.y, Z[q] = pt.z;
  }
  std::vector<float> cand_d2(n);
  std::vector<std::uint32_t> cand_q(n);
  std::vector<float> best(static_cast<std::size_t>(k));
  std::vector<float> near_d2(n);
  std::vector<std::uint32_t> near_q(n);
  // A k-th distance varies little between neighbouring voxels: with 1.2x almost every point passes
  // with a short list (a wider margin lets more candidates into the top-k, a narrower one fails more).
  constexpr float kGuessMargin = 1.44f;  // on squared distances: 1.2x the distance
  float prev_cut = INFINITY;
  grid.sweepPositions(1, [&](const std::uint32_t pos, auto&& ranges) {
    // Skipping a point leaves prev_cut at the last computed one's: it only pre-filters, and the
    // filter is exact whatever its guess (see below), so the normals do not change.
    if (only && !wanted[static_cast<std::size_t>(order[pos])]) return;
    const float px = X[pos], py = Y[pos], pz = Z[pos];
    // The point's own row first: its nearest neighbours are there, so the top-k threshold
    // below is tight from the start and the other rows' candidates mostly fail one comparison.
    std::uint32_t runs[18];
    int nr = 0;
    ranges([&](std::uint32_t lo, std::uint32_t hi) {
      runs[nr] = lo, runs[nr + 1] = hi;
      if (lo <= pos && pos < hi) std::swap(runs[0], runs[nr]), std::swap(runs[1], runs[nr + 1]);
      nr += 2;
    });
    int nc = 0;
    for (int r = 0; r < nr; r += 2) {
      const std::uint32_t lo = runs[r], hi = runs[r + 1];
      float* d2 = cand_d2.data() + nc;
      std::uint32_t* qs = cand_q.data() + nc;
      const int len = static_cast<int>(hi - lo);
#pragma omp simd
      for (int t = 0; t < len; ++t) {
        const float dx = X[lo + t] - px, dy = Y[lo + t] - py, dz = Z[lo + t] - pz;
        d2[t] = dx * dx + dy * dy + dz * dz;
        qs[t] = lo + static_cast<std::uint32_t>(t);
      }
      nc += len;
    }
    if (nc < 3) return;
    // Most candidates lie far beyond the k-th distance. Neighbouring points have about the same
    // k-th distance, so the previous point's (with a margin) pre-filters them in one branch-free
    // pass that keeps their order. When at least k candidates pass, every candidate within the
    // k-th distance passed, so the top-k below and the covariance see exactly what they would
    // see over all candidates; otherwise they run over all of them.
    const float* cd = cand_d2.data();
    const std::uint32_t* cq = cand_q.data();
    if (nc > k && prev_cut < INFINITY) {
      const float guess = prev_cut * kGuessMargin;
      int ns = 0;
      for (int c = 0; c < nc; ++c) {
        near_d2[ns] = cand_d2[c];
        near_q[ns] = cand_q[c];
        ns += cand_d2[c] <= guess ? 1 : 0;
      }
      if (ns >= k) cd = near_d2.data(), cq = near_q.data(), nc = ns;
    }
    // The k-th smallest distance (duplicates counted) from a sorted top-k list: after the first
    // k candidates almost every comparison rejects, so the branch predicts well (a selection
    // over all candidates mispredicts about every other comparison).
    float cut = INFINITY;
    if (nc > k) {
      int nb = 0;
      for (int c = 0; c < nc; ++c) {
        const float d2 = cd[c];
        if (nb == k && !(d2 < best[k - 1])) continue;
        int at = nb < k ? nb++ : k - 1;
        while (at > 0 && best[at - 1] > d2) {
          best[at] = best[at - 1];
          --at;
        }
        best[at] = d2;
      }
      cut = best[k - 1];
    }
    prev_cut = cut;
    // Covariance about the neighbourhood mean, in coordinates relative to p for precision.
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    Eigen::Matrix3f sq = Eigen::Matrix3f::Zero();
    int count = 0;
    for (int c = 0; c < nc && count < k; ++c) {
      if (!(cd[c] <= cut)) continue;
      const std::uint32_t q = cq[c];
      const Eigen::Vector3f d(X[q] - px, Y[q] - py, Z[q] - pz);
      sum += d;
      sq.noalias() += d * d.transpose();
      ++count;
    }
    const float inv = 1.f / static_cast<float>(count);
    const Eigen::Vector3f mean = sum * inv;
    const Eigen::Matrix3f cov = sq * inv - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(cov);
    Eigen::Vector3f nrm = es.eigenvectors().col(0);
    const float len = nrm.norm();
    if (!(len > 0.f)) return;
    nrm /= len;
    if (nrm.dot(Eigen::Vector3f(px, py, pz)) > 0.f) nrm = -nrm;
    normals[static_cast<std::size_t>(order[pos])] = nrm;
  });
  return normals;
}

}  // namespace rasor

namespace rasor {

std::vector<std::uint8_t> facingUp(const Cloud& cloud, const Eigen::Vector3f& up_in, int k, float cell, float max_angle) {
  std::vector<std::uint8_t> out(cloud.size(), 0);
  const CellIndex grid(cloud, {}, cell);
  if (grid.empty() || !(max_angle > 0.f)) return out;
  const Eigen::Vector3f up = up_in.normalized();
  const float cos_max = std::cos(max_angle);
  constexpr int kMaxK = 64;
  k = std::clamp(k, 3, kMaxK);
  constexpr int kMaxCand = 512;
  float cand_d2[kMaxCand], sel[kMaxCand];
  int cand_j[kMaxCand];
  Eigen::Vector3f best_d[kMaxK];
  // Sweep in grid order: neighbourhoods come from monotone row cursors, not per-point searches.
  grid.sweep(1, [&](const int idx, auto&& visit) {
    const std::size_t i = static_cast<std::size_t>(idx);
    const Eigen::Vector3f p = cloud.points[i].getVector3fMap();
    int nc = 0;
    visit([&](int j) {
      if (nc < kMaxCand) {
        cand_d2[nc] = (cloud.points[j].getVector3fMap() - p).squaredNorm();
        cand_j[nc++] = j;
      }
    });
    // The k nearest: all candidates up to the k-th smallest distance (ties beyond k dropped).
    float cut = INFINITY;
    if (nc > k) {
      std::copy(cand_d2, cand_d2 + nc, sel);
      std::nth_element(sel, sel + (k - 1), sel + nc);
      cut = sel[k - 1];
    }
    int count = 0;
    for (int c = 0; c < nc && count < k; ++c)
      if (cand_d2[c] <= cut) best_d[count++] = cloud.points[cand_j[c]].getVector3fMap() - p;
    if (count < 3) return;
    // Orthogonal-regression normal = smallest-eigenvalue eigenvector of the covariance, found
    // by inverse iteration from up: adj(C) is C^-1 up to scale and, for an exactly planar
    // (rank-2) neighbourhood, the projector onto the normal. Planar patches have
    // lambda_0 << lambda_1, so three steps converge far below any useful angle threshold.
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (int c = 0; c < count; ++c) mean += best_d[c];
    mean /= static_cast<float>(count);
    float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    for (int c = 0; c < count; ++c) {
      const Eigen::Vector3f d = best_d[c] - mean;
      xx += d.x() * d.x(); xy += d.x() * d.y(); xz += d.x() * d.z();
      yy += d.y() * d.y(); yz += d.y() * d.z(); zz += d.z() * d.z();
    }
    Eigen::Matrix3f adj;
    adj(0, 0) = yy * zz - yz * yz;
    adj(0, 1) = xz * yz - xy * zz;
    adj(0, 2) = xy * yz - xz * yy;
    adj(1, 1) = xx * zz - xz * xz;
    adj(1, 2) = xy * xz - xx * yz;
    adj(2, 2) = xx * yy - xy * xy;
    adj(1, 0) = adj(0, 1);
    adj(2, 0) = adj(0, 2);
    adj(2, 1) = adj(1, 2);
    Eigen::Vector3f nrm = up;
    bool ok = true;
    for (int it = 0; it < 3 && ok; ++it) {
      nrm = adj * nrm;
      const float len2 = nrm.squaredNorm();
      ok = len2 > 1e-30f;
      if (ok) nrm /= std::sqrt(len2);
    }
    if (ok) out[i] = std::abs(nrm.dot(up)) >= cos_max ? 1 : 0;
  });
  return out;
}

}  // namespace rasor
