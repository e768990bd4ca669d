#include "forces.h"

#include "trig.h"

namespace hairsim {

SegmentForce StretchSpring(const Vec3& d, double rest, double k, bool definite) {
  SegmentForce out;
  const double len = d.norm();
  if (len < 1e-12) return out;
  const double inv_len = 1.0 / len;
  const Vec3 n = d * inv_len;
  const double stretch = len - rest;
  out.force = -k * stretch * n;
  out.energy = 0.5 * k * stretch * stretch;
  double transverse = 1.0 - rest * inv_len;  // negative when compressed
  if (definite) transverse = std::max(0.0, transverse);
  const Mat3 nn = n * n.transpose();
  out.jacobian = -k * (nn + transverse * (Mat3::Identity() - nn));
  return out;
}

Mat3 RestBendFrame(const Vec3& c) {
  const Frame f =
      TransportFrame(Frame{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}, c.normalized());
  Mat3 r;
  r << f.t, f.u, f.v;
  return r;
}

// Transporting commutes with the rotation that takes the unit axes onto
// the parent's (t, u, v), so the parent's frame transported onto the rest
// direction is that rotation applied to RestBendFrame's columns.
Frame BendReferenceFrame(const Frame& parent, const Mat3& rest_frame) {
  Mat3 p;
  p << parent.t, parent.u, parent.v;
  const Mat3 ref = p * rest_frame;
  return {ref.col(0), ref.col(1), ref.col(2)};
}

Eigen::Vector2d BendAngles(const Vec3& d, const Frame& ref) {
  const double c = d.dot(ref.t);
  return {FastAtan2(d.dot(ref.u), c), FastAtan2(d.dot(ref.v), c)};
}

// One angle of BendSpring: alpha = atan2(d.e, d.t). Adds its force and
// Jacobian contributions for E = k/2 alpha^2.
static void AddAngle(const Vec3& d, const Vec3& t, const Vec3& e, double k, bool definite,
                     SegmentForce* out) {
  const double a = d.dot(e), c = d.dot(t);
  const double p = a * a + c * c;
  if (p < 1e-20) return;  // d perpendicular to both axes: the angle is undefined
  const double alpha = FastAtan2(a, c);
  const Vec3 g = (c * e - a * t) * (1.0 / p);  // d alpha / d d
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
