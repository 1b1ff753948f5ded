#include "core/geometry/normals.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/cell_index.h"

namespace rasor {

std::vector<Eigen::Vector3f> estimateNormalsKnn(const Cloud& cloud, int k, float cell) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> normals(cloud.size(), Eigen::Vector3f::Constant(nan));
  const CellIndex grid(cloud, {}, cell);
  if (grid.empty()) return normals;
  k = std::max(3, k);
  std::vector<std::pair<float, int>> cand;
  cand.reserve(64);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& pi = cloud.points[i];
    if (!std::isfinite(pi.x) || !std::isfinite(pi.y) || !std::isfinite(pi.z)) continue;
    const Eigen::Vector3f p = pi.getVector3fMap();
    cand.clear();
    grid.forCellsAround(p, 1, [&](int j) { cand.emplace_back((cloud.points[j].getVector3fMap() - p).squaredNorm(), j); });
    if (cand.size() < 3) continue;
    if (static_cast<int>(cand.size()) > k) {
      std::nth_element(cand.begin(), cand.begin() + (k - 1), cand.end());
      cand.resize(k);
    }
    // Covariance about the neighbourhood mean, in coordinates relative to p for precision.
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    Eigen::Matrix3f sq = Eigen::Matrix3f::Zero();
    for (const auto& c : cand) {
      const Eigen::Vector3f d = cloud.points[c.second].getVector3fMap() - p;
      sum += d;
      sq.noalias() += d * d.transpose();
    }
    const float inv = 1.f / static_cast<float>(cand.size());
    const Eigen::Vector3f mean = sum * inv;
    const Eigen::Matrix3f cov = sq * inv - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
    es.computeDirect(cov);
    Eigen::Vector3f n = es.eigenvectors().col(0);
    const float len = n.norm();
    if (!(len > 0.f)) continue;
    n /= len;
    if (n.dot(p) > 0.f) n = -n;
    normals[i] = n;
  }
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
