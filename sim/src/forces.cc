#include "forces.h"

namespace hairsim {

SegmentForce StretchSpring(const Vec3& d, double rest, double k, bool definite) {
  SegmentForce out;
  const double len = d.norm();
  if (len < 1e-12) return out;
  const Vec3 n = d / len;
  const double stretch = len - rest;
  out.force = -k * stretch * n;
  out.energy = 0.5 * k * stretch * stretch;
  double transverse = 1.0 - rest / len;  // negative when compressed
  if (definite) transverse = std::max(0.0, transverse);
  const Mat3 nn = n * n.transpose();
  out.jacobian = -k * (nn + transverse * (Mat3::Identity() - nn));
  return out;
}

Frame BendReferenceFrame(const Frame& parent, const Vec3& c) {
  const Vec3 t = (c.x() * parent.t + c.y() * parent.u + c.z() * parent.v).normalized();
  return TransportFrame(parent, t);
}

Eigen::Vector2d BendAngles(const Vec3& d, const Frame& ref) {
  const double c = d.dot(ref.t);
  return {std::atan2(d.dot(ref.u), c), std::atan2(d.dot(ref.v), c)};
}

// One angle of BendSpring: alpha = atan2(d.e, d.t). Adds its force and
// Jacobian contributions for E = k/2 alpha^2.
static void AddAngle(const Vec3& d, const Vec3& t, const Vec3& e, double k, bool definite,
                     SegmentForce* out) {
  const double a = d.dot(e), c = d.dot(t);
  const double p = a * a + c * c;
  if (p < 1e-20) return;  // d perpendicular to both axes: the angle is undefined
  const double alpha = std::atan2(a, c);
  const Vec3 g = (c * e - a * t) / p;  // d alpha / d d
  out->force += -k * alpha * g;
  out->energy += 0.5 * k * alpha * alpha;
  Mat3 jac = -k * (g * g.transpose());
  if (!definite) {
    // Hessian of alpha (symmetric): ((a^2 - c^2)(e t^T + t e^T) - 2ac (e e^T - t t^T)) / p^2.
    const Mat3 h = ((a * a - c * c) * (e * t.transpose() + t * e.transpose()) -
                    2.0 * a * c * (e * e.transpose() - t * t.transpose())) /
                   (p * p);
    jac += -k * alpha * h;
  }
  out->jacobian += jac;
}

SegmentForce BendSpring(const Vec3& d, const Frame& ref, double k, bool definite) {
  SegmentForce out;
  AddAngle(d, ref.t, ref.u, k, definite, &out);
  AddAngle(d, ref.t, ref.v, k, definite, &out);
  return out;
}

}  // namespace hairsim
