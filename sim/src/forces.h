// Internal forces of one global segment as small pure functions of the
// segment vector d = x_i - x_(i-1). Each returns the force on node i (node
// i-1 receives its negative), its Jacobian dF/dd and the spring's energy, so
// tests can check force = -dE/dd and the Jacobian against finite differences.
#pragma once

#include "hairsim/sim/math.h"

namespace hairsim {

struct SegmentForce {
  Vec3 force = Vec3::Zero();     // on node i, N
  Mat3 jacobian = Mat3::Zero();  // dF/dd, N / m
  double energy = 0.0;           // J
};

// Soft length spring F = -k (|d| - rest) d/|d| (docs/MODEL.md 2).
// definite = true drops the transverse term when compressed, so the Jacobian
// is negative semi-definite and the implicit system stays positive definite.
SegmentForce StretchSpring(const Vec3& d, double rest, double k, bool definite);

// Bending spring on the two polar angles of the segment relative to its
// reference frame `ref` (the parent frame turned onto the rest direction, so
// the rest angles are zero): theta = atan2(d.u, d.t), phi = atan2(d.v, d.t),
// E = k/2 (theta^2 + phi^2), M = -k theta, -k phi.
// definite = true returns the Gauss-Newton part of the Jacobian only.
SegmentForce BendSpring(const Vec3& d, const Frame& ref, double k, bool definite);

// The two polar angles (theta, phi) of d in frame `ref`, rad.
Eigen::Vector2d BendAngles(const Vec3& d, const Frame& ref);

// The rest frame of a segment in its parent's frame, from the rest
// direction's coefficients on the parent's t, u, v: the parent's own frame
// transported onto that direction, its t, u, v coefficients as columns.
Mat3 RestBendFrame(const Vec3& rest_dir_in_parent);

// Reference frame of a segment: parent frame turned so that its tangent is
// the rest direction (`rest_frame` from RestBendFrame).
Frame BendReferenceFrame(const Frame& parent, const Mat3& rest_frame);

}  // namespace hairsim
