// Small math vocabulary shared by the simulation core.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace hairsim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;

// Orthonormal frame attached to a skeleton segment: t along the segment,
// u and v spanning the plane perpendicular to it.
struct Frame {
  Vec3 t = Vec3::UnitY();
  Vec3 u = Vec3::UnitX();
  Vec3 v = Vec3::UnitZ();
};

// Rotates `x` by the smallest rotation that takes unit vector `from` onto
// unit vector `to` (parallel transport between two segment directions).
inline Vec3 TransportVector(const Vec3& from, const Vec3& to, const Vec3& x) {
  const Vec3 axis = from.cross(to);
  const double c = from.dot(to);
  if (c < -1.0 + 1e-12) {
    // Opposite directions: rotate by pi about any axis perpendicular to `from`.
    Vec3 p = from.unitOrthogonal();
    return 2.0 * p.dot(x) * p - x;
  }
  // Rodrigues with k = axis (|axis| = sin), simplified by 1/(1+c).
  return x * c + axis.cross(x) + axis * (axis.dot(x) / (1.0 + c));
}

// Transports orthonormal frame `f` so that its tangent becomes unit vector
// `t`; u and v are re-orthonormalised to keep round-off from accumulating
// along a chain. The transported u is a unit vector to within round-off
// (|u|^2 = 1 + e, e ~ 1e-16), so one Newton step of 1 / sqrt, u (3 - |u|^2)
// / 2, normalises it to within e^2: no square root or division on the
// chain of frames a wisp's nodes wait on one after another.
inline Frame TransportFrame(const Frame& f, const Vec3& t) {
  Frame out;
  out.t = t;
  Vec3 u = TransportVector(f.t, t, f.u);
  u -= t * t.dot(u);
  out.u = u * (1.5 - 0.5 * u.squaredNorm());
  out.v = t.cross(out.u);
  return out;
}

// Frame whose tangent is `t` (unit), with u chosen deterministically.
inline Frame MakeFrame(const Vec3& t, const Vec3& hint_u) {
  Frame f;
  f.t = t;
  Vec3 u = hint_u - t * t.dot(hint_u);
  if (u.squaredNorm() < 1e-12) u = t.unitOrthogonal();
  f.u = u.normalized();
  f.v = t.cross(f.u);
  return f;
}

// Closest points between segments [p0,p1] and [q0,q1]: returns parameters
// (s on p, t on q) in [0,1]. Robust to parallel and degenerate segments.
inline void ClosestSegmentParams(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                                 double* s_out, double* t_out) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) {
    s = t = 0.0;
  } else if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *s_out = s;
  *t_out = t;
}

// Parameter in [0,1] of the point on segment [a,b] closest to p.
inline double ClosestPointParam(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 <= 1e-18) return 0.0;
  return std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
}

inline double Lerp(double a, double b, double t) {
  return a + (b - a) * t;
}

}  // namespace hairsim
