#pragma once
/// Gaussian affinities between voxels for spectral clustering: a product of a spatial kernel, a
/// colour kernel and (optionally) a surface-orientation kernel. Each factor is a positive
/// definite kernel, so the product is one too, which is what the Nystrom method's one-shot
/// orthogonalisation needs of its sample block.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/common/point_types.h"

namespace rasor::spectral {

/// Per-point features of the points being clustered.
struct Features {
  std::vector<Eigen::Vector3f> xyz;     ///< position (m)
  std::vector<Eigen::Vector3f> rgb;     ///< colour, channels scaled to [0, 1]
  std::vector<Eigen::Vector3f> normal;  ///< unit normal (sign irrelevant), zero when unknown; may be empty

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  /// Features of the listed points only, in the given order.
  Features subset(const std::vector<int>& indices) const;
  /// The positions as a point cloud (for the shared grid searches).
  Cloud::Ptr positions() const;
};

/// Features of cloud points `indices`; `normals` (one per cloud point, NaN = unknown) may be
/// null. Non-finite points must not be listed.
Features makeFeatures(const Cloud& cloud, const std::vector<int>& indices, const std::vector<Eigen::Vector3f>* normals);

/// Scales of the affinity
///   w(i, j) = exp(-|y_i - y_j|^2 / 2 sx^2) * exp(-|c_i - c_j|^2 / 2 sc^2) * exp(-sin^2(n_i, n_j) / 2 sn^2)
///           * t(|x_i - x_j| / R),   R = cutoff * sx,
/// with y = x - a n: every point pushed the distance a into its surface along its normal n
/// (facing the sensor); a = 0 gives the plain Gaussian on positions. sin^2 = 1 - (n_i . n_j)^2
/// ignores the normals' sign. t(r) = (1 - r)^4 (4 r + 1) for r < 1, else 0, is Wendland's
/// compactly supported function, positive definite in 3-D: it makes the affinity exactly 0
/// beyond R (sparse Nystrom blocks) while the product of kernels stays positive definite, as
/// the Nystrom method needs of its sample block. Simply cutting the Gaussian off at R would not:
/// with ~100 samples in reach the dropped tails make A indefinite.
///
/// Why the push: |y_i - y_j|^2 = |dx|^2 - 2a dx.dn + a^2 |dn|^2, and dx.dn is positive across a
/// convex edge and negative across a concave one (the LCCP convexity criterion). So the faces
/// of one box are pulled together at their (convex) edges, a box standing on or against another
/// meets it in a concave crease and is pushed away (near a right-angled crease |y_i - y_j| >=
/// sqrt(2) a), and flat or gently curved surfaces keep their spatial affinity. Being a Gaussian
/// of a per-point feature, the kernel stays positive definite, as the Nystrom method needs.
struct KernelParams {
  float sigma_xyz = 0.02f;    ///< spatial scale (m)
  float crease_offset = 0.f;  ///< a (m); 0 = plain spatial Gaussian; needs normals
  float sigma_rgb = 0.15f;    ///< colour scale (RGB in [0, 1]); <= 0 disables the colour factor
  float sigma_normal = 0.f;   ///< orientation scale (~ rad for small angles); <= 0 disables it
  /// Support radius of the Wendland taper in units of sigma_xyz; beyond it the affinity is 0.
  float cutoff = 3.f;
  float radius() const { return cutoff * sigma_xyz; }
};

/// Evaluates w(i, j) for one feature set.
class Kernel {
 public:
  Kernel(const Features& f, const KernelParams& p);
  /// Affinity in [0, 1]; exactly 0 from the support radius on; 1 on the diagonal.
  double operator()(int i, int j) const {
    const Eigen::Vector3f dx = f_.xyz[i] - f_.xyz[j];
    const float d2 = dx.squaredNorm();
    if (d2 >= r2_) return 0.0;
    const float r = std::sqrt(d2) * inv_radius_;
    const float t = (1.f - r) * (1.f - r) * (1.f - r) * (1.f - r) * (4.f * r + 1.f);
    float e = d2 * ax_;
    if (ac_ > 0) e += (f_.rgb[i] - f_.rgb[j]).squaredNorm() * ac_;
    if ((an_ > 0 || offset_ > 0) && !f_.normal.empty()) {
      const Eigen::Vector3f& a = f_.normal[i];
      const Eigen::Vector3f& b = f_.normal[j];
      // Unknown normals (zero vectors) leave both orientation terms out.
      if (a.squaredNorm() > 0.5f && b.squaredNorm() > 0.5f) {
        const float c = a.dot(b);
        e += std::max(0.f, 1.f - c * c) * an_;
        if (offset_ > 0) e = (dx - offset_ * (a - b)).squaredNorm() * ax_ + (e - d2 * ax_);
      }
    }
    return t * std::exp(-static_cast<double>(e));
  }
  float radius() const { return radius_; }

 private:
  const Features& f_;
  float radius_, r2_, inv_radius_, ax_, ac_, an_, offset_;
};

}  // namespace rasor::spectral
