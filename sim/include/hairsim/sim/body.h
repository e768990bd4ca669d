// The body hair rests on: head (sphere or ellipsoid, posable), neck and
// shoulders (capsules, fixed to the world).
#pragma once

#include <cstdint>
#include <memory>

#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

struct Capsule {
  Vec3 a = Vec3::Zero();  // end points, m
  Vec3 b = Vec3::Zero();
  double radius = 0.0;  // m
};

struct HeadMesh;  // head_mesh.h

struct BodyDef {
  Vec3 head_center = Vec3(0.0, 0.0, 0.0);     // in the head frame (pose applied), m
  Vec3 head_radii = Vec3(0.085, 0.1, 0.095);  // ellipsoid semi-axes x, y, z, m
  // A mesh head (head_mesh.h) in place of the ellipsoid for contacts, the
  // brush and the picture; the ellipsoid is then its box's (BodyForHeadMesh).
  std::shared_ptr<const HeadMesh> head_mesh;
  Capsule neck{Vec3(0.0, -0.07, -0.015), Vec3(0.0, -0.19, -0.02), 0.052};
  Capsule shoulders{Vec3(-0.17, -0.245, -0.03), Vec3(0.17, -0.245, -0.03), 0.065};
};

inline BodyDef DefaultBodyDef() {
  return BodyDef{};
}

// The default neck and shoulders for a head the default's was moved to
// (its centre at `head_center`) and scaled by `scale`: moved and scaled
// with it (a head fitted to imported hair, a mesh head).
void PlaceNeckAndShoulders(const Vec3& head_center, double scale, BodyDef* b);

// Every coordinate finite and within 2 m of the origin, head radii in
// [0.01, 1] m, capsule radii in (0, 1] m.
Status ValidateBodyDef(const BodyDef& def);

// Rigid pose of the head: world = rotation * head + position.
struct HeadPose {
  Vec3 position = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 Apply(const Vec3& p) const { return rotation * p + position; }
};

// Contact of a point-sphere with the body: penetration depth (> 0 inside) and
// outward unit normal.
struct BodyContact {
  double depth = 0.0;
  Vec3 normal = Vec3::UnitY();
};

// A body in a pose, with what every contact query derives from the two
// worked out once: the step asks ~10^4 of them a stage, each of which
// would otherwise turn a quaternion into a rotation, divide by the radii
// and measure the capsules again. Holds `body` by pointer.
struct PosedBody {
  PosedBody(const BodyDef& body, const HeadPose& pose);
  const BodyDef* body;
  Vec3 position;           // of the head frame's origin, m
  Mat3 to_head, to_world;  // rotations world -> head frame and back
  Vec3 inv_radii;          // 1 / head_radii, 1/m
  double min_radius;       // smallest head radius, m
  bool sphere;             // the three radii equal
  Vec3 head_center_world;  // m
  struct CapsuleBound {
    const Capsule* capsule;
    Vec3 axis;        // b - a, m
    double inv_len2;  // 1 / |b - a|^2, 1/m^2 (0 for a point)
  } capsules[2];      // neck, shoulders
  static CapsuleBound Bound(const Capsule& c);
};

// The ear line, in head radii below the head's centre: hair above it lies
// on the scalp (the rest comb lays it in layers there; wet adhesion holds
// it there), hair below it hangs.
inline constexpr double kEarLine = 0.35;

// Whether p (world) is above the posed head's ear line.
inline bool AboveEarLine(const PosedBody& b, const Vec3& p) {
  const Vec3 q = b.to_head * (p - b.position);
  return q.y() > b.body->head_center.y() - kEarLine * b.body->head_radii.y();
}

// Signed distance (approximate for an ellipsoid) of point p to the posed
// head surface, and the outward normal. Exact for a sphere; a mesh head's
// is its field's (HeadMesh::Distance).
double HeadSignedDistance(const PosedBody& body, const Vec3& p, Vec3* normal);
inline double HeadSignedDistance(const BodyDef& body, const HeadPose& pose, const Vec3& p,
                                 Vec3* normal) {
  return HeadSignedDistance(PosedBody(body, pose), p, normal);
}

// Deepest penetration of the capsule [a,b] of radius r into the body; also
// returns, in *s, the parameter along [a,b] of the deepest point. When
// nothing penetrates, depth is <= 0 but may be a bound on the clearance
// rather than the clearance itself.
BodyContact CapsuleBodyContact(const PosedBody& body, const Vec3& a, const Vec3& b, double r,
                               double* s);
// Bit i set (1 <= i < n <= 64): the bounds CapsuleBodyContact starts with
// show capsule [p[i-1], p[i]] of radius r[i] + margin clear of the body,
// so CapsuleBodyContact would return a depth <= 0 for it. The n capsules
// of a chain at once, in a loop the compiler vectorises; a mesh head sets
// no bit.
uint64_t CapsulesClearOfBody(const PosedBody& body, const Vec3* p, const double* r, double margin,
                             int n);
inline BodyContact CapsuleBodyContact(const BodyDef& body, const HeadPose& pose, const Vec3& a,
                                      const Vec3& b, double r, double* s) {
  return CapsuleBodyContact(PosedBody(body, pose), a, b, r, s);
}

}  // namespace hairsim
