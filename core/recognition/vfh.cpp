#include "core/recognition/vfh.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/geometry/normals.h"
#include "core/geometry/pcl_stages.h"
#include "core/recognition/chi_block.h"
#include "core/preprocess/preprocess.h"

namespace rasor {

Eigen::Vector3f principalExtent(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return Eigen::Vector3f::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= double(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const auto& p : points) {
    const Eigen::Vector3d c = es.eigenvectors().transpose() * (p.cast<double>() - mean);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  Eigen::Vector3f e = (hi - lo).cast<float>();
  std::sort(e.data(), e.data() + 3, [](float a, float b) { return a > b; });
  return e;
}

ClusterDescriptor describeCluster(const Cloud& cloud, const std::vector<int>& indices, const DescriptorParams& params) {
  ClusterDescriptor out;
  Cloud sub;
  sub.reserve(indices.size());
  for (int i : indices)
    if (i >= 0 && static_cast<std::size_t>(i) < cloud.size() && isFinite(cloud.points[i])) sub.push_back(cloud.points[i]);
  if (static_cast<int>(sub.size()) < params.min_points) return out;
  sub.width = static_cast<std::uint32_t>(sub.size());
  sub.height = 1;

  PreprocessParams pp;
  pp.crop = false;
  pp.leaf = params.leaf;
  // Uncached: sub is this call's own cloud, never one a cache could know.
  const Preprocessed vox = preprocessUncached(sub, pp);
  const Cloud& v = *vox.cloud;
  const auto normals = estimateNormalsKnn(v, params.normal_k, params.normal_cell);

  // VFH bins NaN normals into arbitrary bins, so only voxels with a normal enter.
  std::vector<Eigen::Vector3f> used, used_normals;
  used.reserve(v.size());
  used_normals.reserve(v.size());
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!normals[i].allFinite()) continue;
    used.push_back(v.points[i].getVector3fMap());
    used_normals.push_back(normals[i]);
    sum += v.points[i].getVector3fMap();
  }
  if (static_cast<int>(used.size()) < params.min_points) return out;
  std::array<float, kVfhBins> hist{};
  if (!vfhSignature(used, used_normals, params.size_component, hist)) return out;
  for (int b = 0; b < kVfhBins; ++b) out.hist[b] = std::isfinite(hist[b]) ? hist[b] : 0.f;
  out.voxels = static_cast<int>(used.size());
  out.centroid = sum / static_cast<float>(out.voxels);
  out.extent = principalExtent(used);
  // Colour from every input point, not the voxel means: averaging a printed surface's colours
  // inside a voxel would invent colours that are on neither the model nor the segment.
  out.colour = colourHistogram(cloud, indices);
  out.valid = true;
  return out;
}

namespace {

float chiTail(const float* a, const float* b, int n) {
  float s = 0.f;
  for (int i = 0; i < n; ++i) {
    const float t = a[i] + b[i];
    const float d = a[i] - b[i];
    s += d * d / (t + 1e-30f);
  }
  return s;
}

}  // namespace

float chiSquare(const float* a, const float* b, int n) { return chiSquareBounded(a, b, INFINITY, n); }

float chiSquareBounded(const float* a, const float* b, float bound, int n) {
  // Blocks of 32 bins with a bound check after each. The viewpoint component (bins 180-307)
  // differs most between unrelated views, so it goes first and most scans stop early.
  constexpr int kBlock = 32;
  auto range = [&](int i0, int i1, float& s) {
    for (; i0 + kBlock <= i1; i0 += kBlock) {
      s += detail::chiBlock<kBlock>(a + i0, b + i0);
      if (s > bound) return false;
    }
    if (i0 < i1) s += chiTail(a + i0, b + i0, i1 - i0);
    return !(s > bound);
  };
  float s = 0.f;
  const int split = n == kVfhBins ? 180 : n;
  if (range(split, n, s)) range(0, split, s);
  return s;
}

}  // namespace rasor
