#include "hairsim/sim/body.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "hairsim/sim/head_mesh.h"

namespace hairsim {

Status ValidateBodyDef(const BodyDef& b) {
  auto point = [](const Vec3& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= 2.0; };
  auto radius = [](double r, double lo) { return std::isfinite(r) && r >= lo && r <= 1.0; };
  if (!point(b.head_center)) return InvalidArgument("body.head_center: must be within 2 m");
  if (!radius(b.head_radii.minCoeff(), 0.01) || !radius(b.head_radii.maxCoeff(), 0.01))
    return InvalidArgument("body.head_radii: each must be in [0.01, 1] m");
  for (const auto& [name, c] :
       {std::pair<const char*, const Capsule*>{"neck", &b.neck}, {"shoulders", &b.shoulders}}) {
    if (!point(c->a) || !point(c->b))
      return InvalidArgument(std::string("body.") + name + ": ends must be within 2 m");
    if (!radius(c->radius, 1e-9))
      return InvalidArgument(std::string("body.") + name + ".radius: must be in (0, 1] m");
  }
  return Status::Ok();
}

void PlaceNeckAndShoulders(const Vec3& head_center, double scale, BodyDef* b) {
  const BodyDef ref;
  auto place = [&](const Vec3& p) { return head_center + scale * (p - ref.head_center); };
  b->neck = {place(ref.neck.a), place(ref.neck.b), scale * ref.neck.radius};
  b->shoulders = {place(ref.shoulders.a), place(ref.shoulders.b), scale * ref.shoulders.radius};
}

PosedBody::PosedBody(const BodyDef& b, const HeadPose& pose)
    : body(&b),
      position(pose.position),
      to_head(pose.rotation.conjugate().toRotationMatrix()),
      to_world(pose.rotation.toRotationMatrix()),
      inv_radii(b.head_radii.cwiseInverse()),
      min_radius(b.head_radii.minCoeff()),
      sphere(b.head_radii.x() == b.head_radii.y() && b.head_radii.y() == b.head_radii.z()),
      head_center_world(pose.Apply(b.head_center)),
      capsules{Bound(b.neck), Bound(b.shoulders)} {}

PosedBody::CapsuleBound PosedBody::Bound(const Capsule& c) {
  const Vec3 axis = c.b - c.a;
  const double len2 = axis.squaredNorm();
  return {&c, axis, len2 > 1e-18 ? 1.0 / len2 : 0.0};
}

double HeadSignedDistance(const PosedBody& pb, const Vec3& p, Vec3* normal) {
  const BodyDef& body = *pb.body;
  if (body.head_mesh != nullptr) {
    Vec3 n;
    const double d = body.head_mesh->Distance(pb.to_head * (p - pb.position), &n);
    *normal = pb.to_world * n;
    return d;
  }
  // Work in the head frame; scale the ellipsoid to a unit sphere.
  const Vec3 q = pb.to_head * (p - pb.position) - body.head_center;
  if (pb.sphere) {  // exact
    const double len = q.norm();
    *normal = len > 1e-12 ? Vec3(pb.to_world * (q * (1.0 / len))) : pb.to_world * Vec3::UnitY();
    return len - body.head_radii.x();
  }
  const Vec3 qs = q.cwiseProduct(pb.inv_radii);     // unit-sphere space
  const Vec3 grad = qs.cwiseProduct(pb.inv_radii);  // gradient direction of |qs|^2
  const double k0 = qs.norm();
  const double k1 = grad.norm();
  // Ellipsoid: first-order distance (|qs| - 1) / |grad |qs||, exact on the
  // surface and a close bound near it, where collisions happen.
  if (k1 < 1e-12) {
    *normal = pb.to_world * Vec3::UnitY();
    return -pb.min_radius;
  }
  const double inv_k1 = 1.0 / k1;
  *normal = pb.to_world * (grad * inv_k1);
  return k0 * (k0 - 1.0) * inv_k1;
}

namespace {

// The bounds the body queries start with, for segment [a, b] (three
// coordinates each). Plain double arithmetic, so that a loop over a
// chain's segments vectorises (Eigen's Vec3 code uses 2-wide packets,
// which stop GCC's loop vectoriser).
struct SegmentBounds {
  // Every point of [a, b] lies within `half` of its midpoint, so a lower
  // bound on the midpoint's clearance less `half` bounds the segment's, m.
  double half;
  // An ellipsoid head, in its frame scaled to the unit sphere (q / radii,
  // which stretches no length by more than 1 / r_min): a point at
  // |q / radii| = k lies at least r_min (k - 1) outside it, and so does
  // HeadSignedDistance's estimate for it. Less `half`, m.
  double head;
  // Squared distance of the midpoint from the neck's and the shoulders'
  // axes (a distance to a segment changes by at most the distance moved), m^2.
  double apart2[2];
};

[[gnu::always_inline]] inline SegmentBounds BoundsOf(const PosedBody& pb, const double* a,
                                                     const double* b) {
  SegmentBounds out;
  double mid[3], len2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    mid[k] = 0.5 * (a[k] + b[k]);
    const double d = b[k] - a[k];
    len2 += d * d;
  }
  out.half = 0.5 * std::sqrt(len2);
  const double e[3] = {mid[0] - pb.position[0], mid[1] - pb.position[1], mid[2] - pb.position[2]};
  double k2 = 0.0;
  for (int r = 0; r < 3; ++r) {
    const Mat3& m = pb.to_head;
    const double q = m(r, 0) * e[0] + m(r, 1) * e[1] + m(r, 2) * e[2] - pb.body->head_center[r];
    const double qs = q * pb.inv_radii[r];
    k2 += qs * qs;
  }
  out.head = pb.min_radius * (std::sqrt(k2) - 1.0) - out.half;
  for (int c = 0; c < 2; ++c) {
    const PosedBody::CapsuleBound& cb = pb.capsules[c];
    double f[3], along = 0.0;
    for (int k = 0; k < 3; ++k) {
      f[k] = mid[k] - cb.capsule->a[k];
      along += f[k] * cb.axis[k];
    }
    along = std::min(std::max(along * cb.inv_len2, 0.0), 1.0);
    double apart2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double g = f[k] - along * cb.axis[k];
      apart2 += g * g;
    }
    out.apart2[c] = apart2;
  }
  return out;
}

// Capsule c of the body is apart from a segment of radius r with bounds s
// when its bound keeps them more than 1 nm apart (against rounding);
// *reach is what the midpoint's distance to its axis exceeds then, m.
[[gnu::always_inline]] inline bool CapsuleApart(const PosedBody& pb, const SegmentBounds& s, int c,
                                                double r, double* reach) {
  *reach = s.half + pb.capsules[c].capsule->radius + r + 1e-9;
  return s.apart2[c] > *reach * *reach;
}

}  // namespace

uint64_t CapsulesClearOfBody(const PosedBody& pb, const Vec3* p, const double* r, double margin,
                             int n) {
  // No bit is always a safe answer: the caller then tests every capsule.
  if (pb.body->head_mesh != nullptr || n > 64) return 0;
  bool clear[64];
  for (int i = 1; i < n; ++i) {
    const SegmentBounds s = BoundsOf(pb, p[i - 1].data(), p[i].data());
    const double ri = r[i] + margin;
    double reach;
    // All three tested, no short cut: a branch would stop the loop's vectorising.
    const int head = s.head >= ri, neck = CapsuleApart(pb, s, 0, ri, &reach),
              shoulders = CapsuleApart(pb, s, 1, ri, &reach);
    clear[i] = (head & neck & shoulders) != 0;
  }
  uint64_t bits = 0;
  for (int i = 1; i < n; ++i) bits |= uint64_t{clear[i]} << i;
  return bits;
}

// Penetration of sphere (p, r) into capsule c.
static BodyContact SphereCapsule(const Capsule& c, const Vec3& p, double r) {
  const double s = ClosestPointParam(c.a, c.b, p);
  const Vec3 q = c.a + s * (c.b - c.a);
  Vec3 d = p - q;
  const double len = d.norm();
  BodyContact out;
  out.normal = len > 1e-12 ? Vec3(d * (1.0 / len)) : Vec3::UnitY();
  out.depth = c.radius + r - len;
  return out;
}

BodyContact CapsuleBodyContact(const PosedBody& pb, const Vec3& a, const Vec3& b, double r,
                               double* s_out) {
  const BodyDef& body = *pb.body;
  BodyContact best;
  best.depth = -1e30;
  double best_s = 0.0;
  auto consider = [&](const BodyContact& c, double s) {
    if (c.depth > best.depth) {
      best = c;
      best_s = s;
    }
  };
  // Bounds first: when one clears by more than r, a negative depth from
  // it stands in for the exact test (most of the hair, most of the time).
  const SegmentBounds bounds = BoundsOf(pb, a.data(), b.data());
  // A mesh head's field changes by at most sqrt(3) a metre (trilinear in
  // samples of a distance), so its value at the midpoint less sqrt(3) half
  // bounds the segment's clearance.
  double head_clear = bounds.head;
  if (body.head_mesh != nullptr) {
    Vec3 n;
    head_clear = HeadSignedDistance(pb, 0.5 * (a + b), &n) - std::sqrt(3.0) * bounds.half;
  }
  if (head_clear >= r) {
    BodyContact c;
    c.depth = r - head_clear;
    consider(c, 0.5);
  } else {
    // Sample the segment at its ends and at the point nearest the head
    // centre (the deepest point for a sphere; close for an ellipsoid).
    // A mesh head's midpoint too, where the field may dip between the ends.
    const double sc = ClosestPointParam(a, b, pb.head_center_world);
    auto sample = [&](double s) {
      BodyContact c;
      c.depth = r - HeadSignedDistance(pb, a + s * (b - a), &c.normal);
      consider(c, s);
    };
    for (double s : {0.0, sc, 1.0}) sample(s);
    if (body.head_mesh != nullptr) sample(0.5);
  }
  // Capsules: closest points between the two segments, unless a bound
  // keeps them apart.
  for (int k = 0; k < 2; ++k) {
    const Capsule& cap = *pb.capsules[k].capsule;
    double reach;
    if (CapsuleApart(pb, bounds, k, r, &reach)) {
      BodyContact c;
      c.depth = reach - std::sqrt(bounds.apart2[k]);
      consider(c, 0.5);
      continue;
    }
    double s, t;
    ClosestSegmentParams(a, b, cap.a, cap.b, &s, &t);
    consider(SphereCapsule(cap, a + s * (b - a), r), s);
  }
  *s_out = best_s;
  return best;
}

}  // namespace hairsim
