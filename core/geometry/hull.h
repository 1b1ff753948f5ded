#pragma once
/// Planar shapes: a numerically stable plane frame (plane rotated onto y = 0) and a grid-based
/// concave hull in that frame, with its boundary rings.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

namespace rasor {

/// Rigid transform that takes a plane ax + by + cz + d = 0 (unit normal) onto the x-z plane:
/// the normal is rotated onto +y by the quaternion about n x e_y, then the plane is moved to
/// y = 0. In this frame y is the signed height above the plane and (x, z) are exact 2-D plane
/// coordinates, so projected points are coplanar by construction (zeroing y), not up to the
/// rounding of a generic point-to-plane projection.
class PlaneFrame {
 public:
  PlaneFrame() = default;
  /// @param coefficients (a, b, c, d); (a, b, c) is normalized here
  explicit PlaneFrame(const Eigen::Vector4f& coefficients);

  /// Sensor frame (m) -> plane frame (m): y = height above the plane along its normal.
  Eigen::Vector3f toPlane(const Eigen::Vector3f& p) const { return rotation_ * p + Eigen::Vector3f(0, offset_, 0); }
  /// Plane frame -> sensor frame.
  Eigen::Vector3f toSensor(const Eigen::Vector3f& q) const {
    return rotation_.transpose() * (q - Eigen::Vector3f(0, offset_, 0));
  }
  /// Signed height of p above the plane (m), positive on the normal's side.
  float height(const Eigen::Vector3f& p) const { return normal_.dot(p) + offset_; }
  /// 2-D plane coordinates (x, z of the plane frame) of p's orthogonal projection.
  Eigen::Vector2f project(const Eigen::Vector3f& p) const {
    return {rotation_.row(0).dot(p), rotation_.row(2).dot(p)};
  }
  /// Sensor-frame point of 2-D plane coordinates (on the plane, y = 0).
  Eigen::Vector3f lift(const Eigen::Vector2f& uv) const { return toSensor({uv.x(), 0.f, uv.y()}); }
  const Eigen::Vector3f& normal() const { return normal_; }

 private:
  Eigen::Matrix3f rotation_ = Eigen::Matrix3f::Identity();
  Eigen::Vector3f normal_{0, 1, 0};
  float offset_ = 0;
};

/// How a GridHull is shaped.
struct HullOptions {
  float resolution = 0.01f;  ///< cell edge (m); grown when the extent would need too many cells
  /// Closing radius (m): concavities and gaps narrower than about twice this are closed, wider
  /// notches stay out (the role of alpha in an alpha shape). 0 = plain occupancy.
  float alpha = 0.05f;
  /// Fill regions not connected to the outside (an object's footprint and the surface it hides).
  bool fill_holes = true;
  /// Occlusion extension (m), 0 = off: cells outside the hull that lie under points above the
  /// surface, have no point below the surface level (nothing seen through or past the surface
  /// there) and are connected to the hull are added, up to this distance from it. It recovers
  /// the part of a surface hidden under the object standing on it, e.g. a box stacked on another.
  float extension = 0.f;
  /// Final dilation (m): voxel centroids stop half a voxel short of a surface's true edge, and a
  /// face flush with that edge (a box stacked flush on another) must still fall inside.
  float margin = 0.f;
  /// Record distances to the hull (before the margin) out to this far, for GridHull::distance.
  float max_distance = 0.f;
  std::size_t max_cells = std::size_t(1) << 22;
};

/// A concave hull on a 2-D grid: cells holding at least one surface point, closed
/// morphologically (dilation then erosion by an octagonal chamfer disc of radius alpha, the
/// grid counterpart of an alpha shape), optionally extended under occluders, with holes filled
/// and a margin added. Point-in-hull is one array lookup, and it is right for any number of
/// rings, holes and components (PCL's prism extraction treats a multi-ring hull as one polygon).
class GridHull {
 public:
  GridHull() = default;
  /// @param surface 2-D plane coordinates (m) of the surface's own points
  /// @param over    plane coordinates of points above the surface (used by the extension only)
  /// @param under   plane coordinates of points below the surface level (extension only)
  GridHull(const std::vector<Eigen::Vector2f>& surface, const std::vector<Eigen::Vector2f>& over,
           const std::vector<Eigen::Vector2f>& under, const HullOptions& options);
  /// Hull of the surface points alone.
  GridHull(const std::vector<Eigen::Vector2f>& surface, const HullOptions& options) : GridHull(surface, {}, {}, options) {}

  bool empty() const { return cells_ == 0; }
  /// True when the 2-D point lies in the hull.
  bool contains(const Eigen::Vector2f& uv) const {
    const int x = static_cast<int>(std::floor((uv.x() - origin_.x()) * inv_));
    const int y = static_cast<int>(std::floor((uv.y() - origin_.y()) * inv_));
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return false;
    return mask_[static_cast<std::size_t>(y) * width_ + x] != 0;
  }
  /// Distance (m) from uv to the hull before the margin was added: 0 inside it, up to
  /// `max_distance` for points within the grid's padding, +inf beyond (or when not recorded).
  float distance(const Eigen::Vector2f& uv) const {
    const int x = static_cast<int>(std::floor((uv.x() - origin_.x()) * inv_));
    const int y = static_cast<int>(std::floor((uv.y() - origin_.y()) * inv_));
    if (x < 0 || y < 0 || x >= width_ || y >= height_ || distance_.empty()) return INFINITY;
    return distance_[static_cast<std::size_t>(y) * width_ + x];
  }
  /// Hull area (m^2).
  double area() const { return static_cast<double>(cells_) * resolution_ * resolution_; }
  /// Area before the margin was added (m^2): the surface itself.
  double coreArea() const { return static_cast<double>(core_cells_) * resolution_ * resolution_; }
  float resolution() const { return resolution_; }
  /// Boundary polygons along cell edges, collinear vertices removed: outer rings counter-clockwise,
  /// holes clockwise (in the (x, z) coordinates of the plane frame). Each ring is closed
  /// implicitly (last vertex connects to the first).
  std::vector<std::vector<Eigen::Vector2f>> rings() const;

 private:
  Eigen::Vector2f origin_{0, 0};
  float resolution_ = 0, inv_ = 0;
  int width_ = 0, height_ = 0;
  std::size_t cells_ = 0, core_cells_ = 0;
  std::vector<std::uint8_t> mask_;
  std::vector<float> distance_;  ///< per cell, m (only when HullOptions::max_distance > 0)
};

/// Even-odd point-in-polygon over all rings together (so holes are holes), for checks and for
/// callers that hold rings instead of a GridHull.
bool insideRings(const std::vector<std::vector<Eigen::Vector2f>>& rings, const Eigen::Vector2f& p);

}  // namespace rasor
