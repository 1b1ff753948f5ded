#include "core/synth/primitives.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace rasor::synth {

void Primitive::finalize() {
  bound_center = origin;
  plane_normal = rotation.col(2);
  plane_offset = plane_normal.dot(origin);
  switch (kind) {
    case Kind::Plane:
      bounded = false;
      bound_radius = std::numeric_limits<float>::infinity();
      break;
    case Kind::Rect:
      bound_radius = Eigen::Vector2f(half.x(), half.y()).norm();
      break;
    case Kind::Box:
    case Kind::Cylinder:
      bound_radius = half.norm();
      break;
    case Kind::Sphere:
      bound_radius = half.x();
      break;
  }
  // A little slack so rounding never rejects a grazing hit.
  if (bounded) bound_radius = bound_radius * 1.0001f + 1e-5f;
}

bool Primitive::intersect(const Eigen::Vector3f& ow, const Eigen::Vector3f& dw, float tmin, float tmax, LocalHit& hit) const {
  if (kind == Kind::Plane || kind == Kind::Rect) {
    // World-space first: most plane tests are rejected by the range check alone.
    const float denom = plane_normal.dot(dw);
    if (std::fabs(denom) < 1e-12f) return false;
    const float height = plane_normal.dot(ow) - plane_offset;
    const float t = -height / denom;
    if (!(t > tmin && t < tmax)) return false;
    const Eigen::Vector3f p = rotation.transpose() * (ow + t * dw - origin);
    if (kind == Kind::Rect && (std::fabs(p.x()) > half.x() || std::fabs(p.y()) > half.y())) return false;
    hit.t = t;
    hit.face = 0;
    hit.point = Eigen::Vector3f(p.x(), p.y(), 0.f);
    hit.normal = Eigen::Vector3f(0, 0, height >= 0.f ? 1.f : -1.f);
    return true;
  }
  const Eigen::Vector3f o = rotation.transpose() * (ow - origin);
  const Eigen::Vector3f d = rotation.transpose() * dw;
  switch (kind) {
    case Kind::Plane:
    case Kind::Rect:
      return false;  // handled above
    case Kind::Box: {
      float t_near = -std::numeric_limits<float>::infinity(), t_far = std::numeric_limits<float>::infinity();
      int axis = -1;
      bool positive_face = false;
      for (int i = 0; i < 3; ++i) {
        if (std::fabs(d[i]) < 1e-12f) {
          if (std::fabs(o[i]) > half[i]) return false;
          continue;
        }
        const float inv = 1.f / d[i];
        float t0 = (-half[i] - o[i]) * inv, t1 = (half[i] - o[i]) * inv;
        bool pos = false;  // entering through the -half plane unless the ray runs towards -axis
        if (t0 > t1) {
          std::swap(t0, t1);
          pos = true;
        }
        if (t0 > t_near) {
          t_near = t0;
          axis = i;
          positive_face = pos;
        }
        t_far = std::min(t_far, t1);
      }
      if (axis < 0 || t_near > t_far || !(t_near > tmin && t_near < tmax)) return false;
      hit.t = t_near;
      hit.face = 2 * axis + (positive_face ? 0 : 1);
      hit.point = o + t_near * d;
      hit.normal = Eigen::Vector3f::Zero();
      hit.normal[axis] = positive_face ? 1.f : -1.f;
      return true;
    }
    case Kind::Cylinder: {
      const float r = half.x(), hh = half.z();
      bool found = false;
      const float a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-14f) {
        const float b = o.x() * d.x() + o.y() * d.y();
        const float c = o.x() * o.x() + o.y() * o.y() - r * r;
        const float disc = b * b - a * c;
        if (disc >= 0.f && c > 0.f) {  // c > 0: origin outside the infinite cylinder
          const float t = (-b - std::sqrt(disc)) / a;
          const float z = o.z() + t * d.z();
          if (t > tmin && t < tmax && std::fabs(z) <= hh) {
            hit.t = t;
            hit.face = 0;
            hit.point = o + t * d;
            hit.normal = Eigen::Vector3f(hit.point.x(), hit.point.y(), 0.f) / r;
            found = true;
          }
        }
      }
      if (std::fabs(d.z()) > 1e-12f) {
        for (const float zc : {hh, -hh}) {
          // Only the cap facing the origin can be an entry point.
          if ((zc > 0.f) != (o.z() > zc)) continue;
          const float t = (zc - o.z()) / d.z();
          if (!(t > tmin && t < tmax) || (found && t >= hit.t)) continue;
          const Eigen::Vector3f p = o + t * d;
          if (p.x() * p.x() + p.y() * p.y() > r * r) continue;
          hit.t = t;
          hit.face = zc > 0.f ? kPosZ : kNegZ;
          hit.point = Eigen::Vector3f(p.x(), p.y(), zc);
          hit.normal = Eigen::Vector3f(0, 0, zc > 0.f ? 1.f : -1.f);
          found = true;
        }
      }
      return found;
    }
    case Kind::Sphere: {
      const float r = half.x();
      const float a = d.squaredNorm();
      const float b = o.dot(d);
      const float c = o.squaredNorm() - r * r;
      const float disc = b * b - a * c;
      if (disc < 0.f || c <= 0.f) return false;
      const float t = (-b - std::sqrt(disc)) / a;
      if (!(t > tmin && t < tmax)) return false;
      hit.t = t;
      hit.face = 0;
      hit.point = o + t * d;
      hit.normal = hit.point / r;
      return true;
    }
  }
  return false;
}

std::array<Eigen::Vector3f, 8> Primitive::corners() const {
  std::array<Eigen::Vector3f, 8> c;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f local(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(), k & 4 ? half.z() : -half.z());
    c[static_cast<std::size_t>(k)] = rotation * local + origin;
  }
  return c;
}

Eigen::Vector2f Primitive::surfaceCoords(int face, const Eigen::Vector3f& p) const {
  switch (kind) {
    case Kind::Plane:
    case Kind::Rect:
      return {p.x(), p.y()};
    case Kind::Box:
      // u runs horizontally around the box, v upwards (z), so prints stand upright on the sides.
      if (face == kPosX || face == kNegX) return {face == kPosX ? p.y() : -p.y(), p.z()};
      if (face == kPosY || face == kNegY) return {face == kNegY ? p.x() : -p.x(), p.z()};
      return {p.x(), p.y()};
    case Kind::Cylinder:
      if (face == 0) return {half.x() * std::atan2(p.y(), p.x()), p.z()};
      return {p.x(), p.y()};
    case Kind::Sphere:
      return {half.x() * std::atan2(p.y(), p.x()), half.x() * std::asin(std::clamp(p.z() / half.x(), -1.f, 1.f))};
  }
  return {0, 0};
}

}  // namespace rasor::synth
