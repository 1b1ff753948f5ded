#pragma once
/// Analytic primitives of the virtual Kinect and their ray intersection.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <string>

namespace rasor::synth {

/// Face indices (box: all six; cylinder: side = 0, caps +z / -z; plane, rect, sphere: 0).
enum Face : int { kPosX = 0, kNegX = 1, kPosY = 2, kNegY = 3, kPosZ = 4, kNegZ = 5 };

/// One surface crossing in the primitive's local frame.
struct LocalHit {
  float t = std::numeric_limits<float>::infinity();  ///< ray parameter (world ray: o + t d)
  int face = 0;
  Eigen::Vector3f point{0, 0, 0};   ///< local coordinates
  Eigen::Vector3f normal{0, 0, 1};  ///< local unit normal (outward; planes: towards the ray origin)
};

struct Primitive {
  enum class Kind { Plane, Rect, Box, Cylinder, Sphere };
  Kind kind = Kind::Box;
  /// Local-to-world rotation and origin. Local frames: plane/rect lie in z = 0 (normal +z), box
  /// and sphere are centred, the cylinder's axis is z, centred on its mid-height.
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f origin{0, 0, 0};
  /// Half extents: rect (hx, hy, 0), box (hx, hy, hz), cylinder (r, r, h/2), sphere (r, r, r).
  Eigen::Vector3f half{0, 0, 0};
  /// Material index per face (see Face).
  std::array<int, 6> material{};
  /// Ground-truth label (1 furniture, 10 (k + 1) object k).
  std::uint32_t label = 1;
  /// 0 furniture, k >= 1 object k.
  int object = 0;
  /// World bounding sphere; unbounded for infinite planes.
  Eigen::Vector3f bound_center{0, 0, 0};
  float bound_radius = 0.f;
  bool bounded = true;
  /// World normal and offset (n . x = offset) of planes and rects, for the world-space fast path.
  Eigen::Vector3f plane_normal{0, 0, 1};
  float plane_offset = 0.f;

  /// Computes the bounding sphere and plane data from kind, half and pose.
  void finalize();

  /// First crossing of the world ray o + t d with t in (tmin, tmax); d need not be unit length.
  /// Rays starting inside a closed primitive do not hit it.
  bool intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmin, float tmax, LocalHit& hit) const;

  /// Cheap rejection: false when the ray certainly misses the bounding sphere.
  bool mayHit(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
    if (!bounded) return true;
    const Eigen::Vector3f oc = bound_center - o;
    const float dd = d.squaredNorm();
    const float proj = oc.dot(d);
    if (proj < 0.f && oc.squaredNorm() > bound_radius * bound_radius) return false;  // behind
    return oc.squaredNorm() - proj * proj / dd <= bound_radius * bound_radius;
  }

  /// World corners of the primitive's oriented bounding box (meaningless for infinite planes).
  std::array<Eigen::Vector3f, 8> corners() const;

  /// Texture coordinates (m) of a local surface point on a face.
  Eigen::Vector2f surfaceCoords(int face, const Eigen::Vector3f& p) const;
};

}  // namespace rasor::synth
