// The dual skeleton of a wisp: transported frames along the global skeleton
// and the local skeleton placed from them (docs/MODEL.md 1).
#pragma once

#include "hairsim/sim/math.h"

namespace hairsim {

struct HairModel;
struct HeadPose;
struct PosedBody;

// Wet hair pressed onto the scalp (MaterialDef::wet_adhesion): where a
// wet node's global position lies within wet_adhesion_reach of its rest
// on the head, its local offset loses a share p = f WetAdhesionShare(h) of
// its part along the head's normal (h its height above that rest, f its
// wetness), rescaled to its length: wet curls lie flat on the scalp
// instead of standing above it, and every local segment keeps its length.
// Dry hair, and a material without wet adhesion, are untouched.
struct ScalpPress {
  const PosedBody* body = nullptr;  // nullptr: nothing is pressed (the rest groom)
  const double* wetness = nullptr;  // per node, all wisps
  const double* radius = nullptr;   // per node, all wisps, m
};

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

// Frame i and local node i of a wisp from global nodes i-1 and i, frame i-1
// and local node i-1. The frame is frame i-1 transported to segment i; the
// local node is local_i = local_(i-1) + (x_i - x_(i-1)) + d_i w_i, with w_i
// the unit vector at the style angle in the plane perpendicular to segment
// i (turned by `press` for wet hair on the scalp), and d_i =
// LocalOffset(dl_i, |x_i - x_(i-1)|), so every local segment has length dl_i
// exactly while dg_i <= dl_i. `n` is node i's index; the pointers point at
// node i (the body pass re-places the nodes it moves).
void PlaceNode(const HairModel& model, const ScalpPress& press, int n, const Vec3* x, Frame* frame,
               Vec3* local);

// Frame 0 and local node 0 of wisp w (the pointers point at its root): the
// posed root frame, and the root itself.
void PlaceRoot(const HairModel& model, const HeadPose& pose, int w, const Vec3* x, Frame* frame,
               Vec3* local);

// Frames and local skeleton of wisp w (nnode entries from `frames` and
// `local`) from the global nodes `x` (all wisps): the posed root frame, the
// root (PlaceRoot), then PlaceNode root to tip.
void ComputeSkeletons(const HairModel& model, const HeadPose& pose, const ScalpPress& press, int w,
                      const Vec3* x, Frame* frames, Vec3* local);

// The frames strands are placed in across a wisp (BuildStrandGeometry, and
// the import that measures strands against them): root frame `root`
// transported node to node along the curve through `local` (nnode points),
// each node's tangent from its neighbours (one-sided at the ends).
void CrossSectionFrames(const Frame& root, const Vec3* local, int nnode, Frame* frames);

// Keeps each global segment of wisp w no longer than its local length
// (docs/MODEL.md 1: the global segment may never exceed dl_i), walking from the
// root. Returns how many segments were shortened.
int LimitGlobalLengths(const HairModel& model, int w, Vec3* x);

}  // namespace hairsim
