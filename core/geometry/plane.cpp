#include "core/geometry/plane.h"

#include "core/geometry/moments.h"

#include <Eigen/Eigenvalues>
#include <random>

namespace rasor {

Eigen::Vector4f fitPlaneLeastSquares(const Cloud& cloud, const std::vector<int>& indices) {
  const Eigen::Vector3d mean = meanOf(cloud, indices);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatterAbout(cloud, indices, mean));
  const Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  return {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()), static_cast<float>(-n.dot(mean))};
}

PlaneFit ransacPlane(const Cloud& cloud, const std::vector<int>& indices_in, const RansacOptions& o) {
  std::vector<int> all;
  const std::vector<int>* idx = &indices_in;
  if (indices_in.empty()) {
    all.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (std::isfinite(cloud.points[i].z)) all.push_back(static_cast<int>(i));
    idx = &all;
  }
  const auto& ids = *idx;
  PlaneFit best;
  if (ids.size() < 3) return best;
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, ids.size() - 1);
  const bool constrained = o.axis.squaredNorm() > 0;
  const Eigen::Vector3f axis = constrained ? o.axis.normalized() : Eigen::Vector3f::Zero();
  const float cos_max = std::cos(o.max_angle);

  // Score hypotheses on a subsample for speed, then collect inliers once for the winner. The
  // subsample's coordinates are copied into one array per axis: every hypothesis reads them all,
  // and contiguous floats vectorise where strided 32-byte points did not (same arithmetic, so the
  // same counts).
  const std::size_t stride = std::max<std::size_t>(1, ids.size() / 4000);
  const std::size_t ns = (ids.size() + stride - 1) / stride;
  std::vector<float> sx(ns), sy(ns), sz(ns);
  for (std::size_t k = 0, j = 0; k < ids.size(); k += stride, ++j) {
    const auto& p = cloud.points[ids[k]];
    sx[j] = p.x, sy[j] = p.y, sz[j] = p.z;
  }
  std::size_t best_count = 0;
  Eigen::Vector4f best_model(0, 0, 0, 0);
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3f a = cloud.points[ids[pick(rng)]].getVector3fMap();
    const Eigen::Vector3f b = cloud.points[ids[pick(rng)]].getVector3fMap();
    const Eigen::Vector3f c = cloud.points[ids[pick(rng)]].getVector3fMap();
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float len = n.norm();
    if (len < 1e-9f) continue;
    n /= len;
    if (constrained && std::abs(n.dot(axis)) < cos_max) continue;
    const float d = -n.dot(a);
    const float nx = n.x(), ny = n.y(), nz = n.z(), dist = o.distance;
    std::size_t count = 0;
    // Integer counts: the same with or without SIMD, which the compiler does not risk on its own.
#pragma omp simd reduction(+ : count)
    for (std::size_t j = 0; j < ns; ++j) count += std::abs(nx * sx[j] + ny * sy[j] + nz * sz[j] + d) <= dist ? 1 : 0;
    if (count > best_count) {
      best_count = count;
      best_model << n, d;
    }
  }
  if (best_count == 0) return best;

  auto collect = [&](const Eigen::Vector4f& m) {
    std::vector<int> in;
    for (int i : ids) {
      const auto& p = cloud.points[i];
      if (std::abs(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3]) <= o.distance) in.push_back(i);
    }
    return in;
  };
  best.inliers = collect(best_model);
  best.coefficients = best_model;
  if (o.refine && best.inliers.size() >= 3) {
    const Eigen::Vector4f refined = fitPlaneLeastSquares(cloud, best.inliers);
    if (!constrained || std::abs(refined.head<3>().dot(axis)) >= cos_max) {
      auto in = collect(refined);
      if (in.size() >= best.inliers.size() * 9 / 10) {
        best.inliers = std::move(in);
        best.coefficients = refined;
      }
    }
  }
  // Orient the normal: towards the given axis, or towards the sensor at the origin.
  Eigen::Vector3f n = best.coefficients.head<3>();
  const bool flip = constrained ? n.dot(axis) < 0 : best.coefficients[3] < 0;
  if (flip) best.coefficients = -best.coefficients;
  return best;
}

}  // namespace rasor
