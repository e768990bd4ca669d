// The dual skeleton of a wisp: transported frames along the global skeleton
// and the local skeleton placed from them (MODEL.md 1).
#pragma once

#include "hairsim/sim/math.h"

namespace hairsim {

struct HairModel;
struct HeadPose;

// Distance of the local node from the global segment's line, given the local
// length dl and the global length dg: sqrt(dl^2 - dg^2), 0 when dg >= dl.
inline double LocalOffset(double dl, double dg) {
  const double s = dl * dl - dg * dg;
  return s > 0.0 ? std::sqrt(s) : 0.0;
}

// Frames of wisp w (nnode entries from `frames`): frames[0] is the posed root
// frame, frames[i] the root frame transported along segments 1..i.
void ComputeWispFrames(const HairModel& model, const HeadPose& pose, int w, const Vec3* x,
                       Frame* frames);

// Local skeleton of wisp w: local_i = local_(i-1) + (x_i - x_(i-1)) + d_i w_i,
// with w_i the unit vector at the style angle in the plane perpendicular to
// segment i, and d_i = LocalOffset(dl_i, |x_i - x_(i-1)|). So every local
// segment has length dl_i exactly while dg_i <= dl_i.
void ComputeLocalSkeleton(const HairModel& model, int w, const Vec3* x, const Frame* frames,
                          Vec3* local);

// Keeps each global segment of wisp w no longer than its local length
// (MODEL.md 1: the global segment may never exceed dl_i), walking from the
// root. Returns how many segments were shortened.
int LimitGlobalLengths(const HairModel& model, int w, Vec3* x);

}  // namespace hairsim
