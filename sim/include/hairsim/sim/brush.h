// A brush on the picture: what a ray from the eye through a point of the
// image meets first. Hair when a section of a local skeleton (its capsule
// of the current radius) comes within `radius` of the ray; else, through
// a gap in the hair, the scalp (the posed head ellipsoid); the neck and
// shoulders stop the ray (a spray there reaches no hair behind them).
// The front-end's "spray here" applies its substance in a sphere of
// `radius` at the point hit.
#pragma once

#include "hairsim/sim/math.h"

namespace hairsim {

struct HairModel;
struct HairState;

struct BrushHit {
  enum class What { kNone, kHair, kScalp, kBody };
  What what = What::kNone;
  Vec3 point = Vec3::Zero();  // on the hair's axis or the scalp, m
  double distance = 0.0;      // from the ray's origin along it, m
};
const char* BrushHitName(BrushHit::What what);

// `direction` need not be unit; `radius` (m) > 0.
BrushHit CastBrush(const HairModel& model, const HairState& state, const Vec3& origin,
                   const Vec3& direction, double radius);

// Where a tool aimed along the ray and held `standoff` (m) short of what it
// points at sits (the blow dryer's nozzle): before the first hair or scalp
// the ray meets within 2 cm, or, where it meets neither, before the ray's
// point nearest the head's centre (never behind the ray's origin).
Vec3 AimPoint(const HairModel& model, const HairState& state, const Vec3& origin,
              const Vec3& direction, double standoff);

}  // namespace hairsim
