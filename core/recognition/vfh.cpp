#include "core/recognition/vfh.h"

#include <pcl/features/vfh.h>
#include <pcl/search/brute_force.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/geometry/normals.h"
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
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr nrm(new pcl::PointCloud<pcl::Normal>);
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> used;
  used.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!normals[i].allFinite()) continue;
    xyz->push_back(pcl::PointXYZ(v.points[i].x, v.points[i].y, v.points[i].z));
    pcl::Normal n;
    n.normal_x = normals[i].x();
    n.normal_y = normals[i].y();
    n.normal_z = normals[i].z();
    n.curvature = 0.f;
    nrm->push_back(n);
    sum += v.points[i].getVector3fMap();
    used.push_back(v.points[i].getVector3fMap());
  }
  if (static_cast<int>(xyz->size()) < params.min_points) return out;
  xyz->width = nrm->width = static_cast<std::uint32_t>(xyz->size());
  xyz->height = nrm->height = 1;
  xyz->is_dense = nrm->is_dense = true;

  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(xyz);
  vfh.setInputNormals(nrm);
  // VFH itself uses no neighbourhoods, but PCL's Feature insists on a search object; brute force
  // costs nothing to set up (a k-d tree would be built for nothing: 0.1 ms per segment).
  vfh.setSearchMethod(pcl::search::BruteForce<pcl::PointXYZ>::Ptr(new pcl::search::BruteForce<pcl::PointXYZ>(false)));
  vfh.setViewPoint(0.f, 0.f, 0.f);
  vfh.setFillSizeComponent(params.size_component);
  vfh.setNormalizeBins(true);
  vfh.setNormalizeDistance(false);  // with the size component on: absolute distances (cm bins)
  pcl::PointCloud<pcl::VFHSignature308> sig;
  vfh.compute(sig);
  if (sig.size() != 1) return out;
  for (int b = 0; b < kVfhBins; ++b) {
    const float h = sig.points[0].histogram[b];
    out.hist[b] = std::isfinite(h) ? h : 0.f;
  }
  out.voxels = static_cast<int>(xyz->size());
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
