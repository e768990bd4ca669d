#include "hairsim/sim/brush.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {
namespace {

// Closest approach of the ray o + t d (d unit, t >= 0) to the segment
// a-b: t along the ray, the point on the segment and their distance.
struct Approach {
  double t = 0, distance = 0;
  Vec3 on_segment;
};
Approach RaySegment(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b) {
  const Vec3 e = b - a, w = o - a;
  const double ee = e.squaredNorm(), de = d.dot(e), dw = d.dot(w), ew = e.dot(w);
  const double den = ee - de * de;  // |e|^2 |d|^2 - (d.e)^2, d unit
  double s = 0.0;                   // along the segment, [0, 1]
  if (ee > 1e-18) s = den > 1e-12 * ee ? std::clamp((ew - de * dw) / den, 0.0, 1.0) : 0.0;
  double t = std::max(0.0, de * s - dw);
  // The segment's point nearest the ray's point, then the ray's nearest
  // that (one more step of the alternation settles the clamps).
  if (ee > 1e-18) s = std::clamp((o + t * d - a).dot(e) / ee, 0.0, 1.0);
  const Vec3 p = a + s * e;
  t = std::max(0.0, (p - o).dot(d));
  return {t, (o + t * d - p).norm(), p};
}

// First t >= 0 at which the ray meets a mesh head, by sphere tracing its
// field (steps of the distance, which never pass the surface), or +inf
// once the ray is 5 m out or 256 steps have not reached it.
double RayHeadMesh(const HairModel& model, const HairState& state, const Vec3& o, const Vec3& d) {
  const PosedBody head(model.body, state.head_pose);
  double t = 0.0;
  for (int step = 0; step < 256 && t < 5.0; ++step) {
    Vec3 n;
    const double dist = HeadSignedDistance(head, o + t * d, &n);
    if (dist < 1e-4) return t;
    t += dist;
  }
  return std::numeric_limits<double>::infinity();
}

// First t >= 0 at which the ray meets the posed head ellipsoid (or mesh), or +inf.
double RayHead(const HairModel& model, const HairState& state, const Vec3& o, const Vec3& d) {
  if (model.body.head_mesh != nullptr) return RayHeadMesh(model, state, o, d);
  const HeadPose& pose = state.head_pose;
  const Vec3& r = model.body.head_radii;
  // In the head's frame, scaled so the ellipsoid is the unit sphere.
  const Vec3 q0 =
      (pose.rotation.conjugate() * (o - pose.position) - model.body.head_center).cwiseQuotient(r);
  const Vec3 qd = (pose.rotation.conjugate() * d).cwiseQuotient(r);
  const double a = qd.squaredNorm(), b = q0.dot(qd), c = q0.squaredNorm() - 1.0;
  const double disc = b * b - a * c;
  if (disc < 0.0 || a <= 0.0) return std::numeric_limits<double>::infinity();
  const double t0 = (-b - std::sqrt(disc)) / a, t1 = (-b + std::sqrt(disc)) / a;
  if (t0 >= 0.0) return t0;
  return t1 >= 0.0 ? 0.0 : std::numeric_limits<double>::infinity();  // inside: at once
}

// First t >= 0 at which the ray enters capsule c (the entry of the
// sphere at the closest approach: exact at the ends, close along the side).
double RayCapsule(const Capsule& c, const Vec3& o, const Vec3& d) {
  const Approach a = RaySegment(o, d, c.a, c.b);
  if (a.distance > c.radius) return std::numeric_limits<double>::infinity();
  return std::max(0.0, a.t - std::sqrt(c.radius * c.radius - a.distance * a.distance));
}

}  // namespace

const char* BrushHitName(BrushHit::What what) {
  switch (what) {
    case BrushHit::What::kHair:
      return "hair";
    case BrushHit::What::kScalp:
      return "scalp";
    case BrushHit::What::kBody:
      return "body";
    case BrushHit::What::kNone:
      break;
  }
  return "none";
}

BrushHit CastBrush(const HairModel& model, const HairState& state, const Vec3& origin,
                   const Vec3& direction, double radius) {
  BrushHit hit;
  const double len = direction.norm();
  if (!(len > 0.0) || !(radius > 0.0) || !origin.allFinite() || !direction.allFinite()) return hit;
  const Vec3 d = direction / len;
  double best = std::numeric_limits<double>::infinity();
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const Approach a = RaySegment(origin, d, state.local[n - 1], state.local[n]);
      if (a.distance <= radius + state.radius[n] && a.t < best) {
        best = a.t;
        hit = {BrushHit::What::kHair, a.on_segment, a.t};
      }
    }
  const double t_head = RayHead(model, state, origin, d);
  if (t_head < best) hit = {BrushHit::What::kScalp, origin + t_head * d, t_head}, best = t_head;
  for (const Capsule* c : {&model.body.neck, &model.body.shoulders})
    if (const double t = RayCapsule(*c, origin, d); t < best)
      hit = {BrushHit::What::kBody, origin + t * d, t}, best = t;
  return hit;
}

Vec3 AimPoint(const HairModel& model, const HairState& state, const Vec3& origin,
              const Vec3& direction, double standoff) {
  const Vec3 d = direction.normalized();
  const BrushHit hit = CastBrush(model, state, origin, d, 0.02);
  const Vec3 head = state.head_pose.Apply(model.body.head_center);
  const double along = hit.what == BrushHit::What::kHair || hit.what == BrushHit::What::kScalp
                           ? hit.distance
                           : (head - origin).dot(d);
  return origin + std::max(0.0, along - standoff) * d;
}

}  // namespace hairsim
