#include "core/spectral/affinity.h"

#include <algorithm>
#include <cmath>

namespace rasor::spectral {

Features Features::subset(const std::vector<int>& indices) const {
  Features s;
  s.xyz.reserve(indices.size());
  s.rgb.reserve(indices.size());
  for (int i : indices) {
    s.xyz.push_back(xyz[i]);
    s.rgb.push_back(rgb[i]);
  }
  if (!normal.empty()) {
    s.normal.reserve(indices.size());
    for (int i : indices) s.normal.push_back(normal[i]);
  }
  return s;
}

Cloud::Ptr Features::positions() const {
  Cloud::Ptr c(new Cloud);
  c->resize(xyz.size());
  for (std::size_t i = 0; i < xyz.size(); ++i) c->points[i].getVector3fMap() = xyz[i];
  return c;
}

Features makeFeatures(const Cloud& cloud, const std::vector<int>& indices, const std::vector<Eigen::Vector3f>* normals) {
  Features f;
  f.xyz.reserve(indices.size());
  f.rgb.reserve(indices.size());
  for (int i : indices) {
    const PointT& p = cloud.points[i];
    f.xyz.push_back(p.getVector3fMap());
    f.rgb.emplace_back(p.r / 255.f, p.g / 255.f, p.b / 255.f);
  }
  if (normals) {
    f.normal.reserve(indices.size());
    for (int i : indices) {
      const Eigen::Vector3f& n = (*normals)[i];
      f.normal.push_back(n.allFinite() && n.squaredNorm() > 0.5f ? n.normalized() : Eigen::Vector3f::Zero());
    }
  }
  return f;
}

Kernel::Kernel(const Features& f, const KernelParams& p)
    : f_(f),
      radius_(p.cutoff * p.sigma_xyz),
      r2_(radius_ * radius_),
      inv_radius_(radius_ > 0 ? 1.f / radius_ : 0.f),
      ax_(1.f / (2.f * p.sigma_xyz * p.sigma_xyz)),
      ac_(p.sigma_rgb > 0 ? 1.f / (2.f * p.sigma_rgb * p.sigma_rgb) : 0.f),
      an_(p.sigma_normal > 0 ? 1.f / (2.f * p.sigma_normal * p.sigma_normal) : 0.f),
      offset_(std::max(0.f, p.crease_offset)) {}

}  // namespace rasor::spectral
