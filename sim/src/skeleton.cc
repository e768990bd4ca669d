#include "skeleton.h"

#include <algorithm>

#include "hairsim/sim/body.h"
#include "hairsim/sim/model.h"

namespace hairsim {
namespace {

Frame PosedRootFrame(const HairModel& model, const HeadPose& pose, int w) {
  const Frame& r = model.root_frame[w];
  Frame f;
  f.t = pose.rotation * r.t;
  f.u = pose.rotation * r.u;
  f.v = pose.rotation * r.v;
  return f;
}

// Unit tangent of a segment; a collapsed segment keeps its parent's.
Vec3 SegmentTangent(const Vec3& seg, double len, const Frame& parent) {
  return len > 1e-12 ? Vec3(seg * (1.0 / len)) : parent.t;
}

// The local offset `off` (length d > 0) of node n at global position x,
// pressed onto the scalp (ScalpPress).
Vec3 PressedOffset(const MaterialDef& mat, const ScalpPress& press, int n, const Vec3& x,
                   const Vec3& off, double d) {
  const double f = press.wetness[n];
  if (!(f > 0.0) || !(mat.wet_adhesion > 0.0)) return off;
  if (!AboveEarLine(*press.body, x)) return off;
  Vec3 normal;
  const double h =
      HeadSignedDistance(*press.body, x, &normal) - WetAdhesionRest(mat, press.radius[n]);
  const double p = f * WetAdhesionShare(mat, h);
  if (!(p > 0.0)) return off;
  const Vec3 flat = off - p * off.dot(normal) * normal;
  const double len = flat.norm();
  return len > 1e-9 * d ? Vec3(flat * (d / len)) : off;
}

}  // namespace

void ComputeWispFrames(const HairModel& model, const HeadPose& pose, int w, const Vec3* x,
                       Frame* frames) {
  frames[0] = PosedRootFrame(model, pose, w);
  const int base = model.Node(w, 0);
  for (int i = 1; i < model.nnode; ++i) {
    const Vec3 d = x[base + i] - x[base + i - 1];
    frames[i] = TransportFrame(frames[i - 1], SegmentTangent(d, d.norm(), frames[i - 1]));
  }
}

void PlaceNode(const HairModel& model, const ScalpPress& press, int n, const Vec3* x, Frame* frame,
               Vec3* local) {
  const Vec3 seg = x[0] - x[-1];
  const double len = seg.norm();
  frame[0] = TransportFrame(frame[-1], SegmentTangent(seg, len, frame[-1]));
  const double d = LocalOffset(model.local_length[n], len);
  const Eigen::Vector2d& w_dir = model.style_dir[n];
  Vec3 off = d * (w_dir.x() * frame[0].u + w_dir.y() * frame[0].v);
  if (press.body != nullptr && d > 0.0) off = PressedOffset(model.material, press, n, x[0], off, d);
  local[0] = local[-1] + seg + off;
}

void PlaceRoot(const HairModel& model, const HeadPose& pose, int w, const Vec3* x, Frame* frame,
               Vec3* local) {
  frame[0] = PosedRootFrame(model, pose, w);
  local[0] = x[model.Node(w, 0)];
}

void ComputeSkeletons(const HairModel& model, const HeadPose& pose, const ScalpPress& press, int w,
                      const Vec3* x, Frame* frames, Vec3* local) {
  const int base = model.Node(w, 0);
  PlaceRoot(model, pose, w, x, frames, local);
  for (int i = 1; i < model.nnode; ++i)
    PlaceNode(model, press, base + i, x + base + i, frames + i, local + i);
}

void CrossSectionFrames(const Frame& root, const Vec3* local, int nnode, Frame* frames) {
  Frame f = root;
  for (int i = 0; i < nnode; ++i) {
    Vec3 t = local[std::min(i + 1, nnode - 1)] - local[std::max(i - 1, 0)];
    t = t.squaredNorm() > 1e-18 ? Vec3(t.normalized()) : f.t;
    f = TransportFrame(f, t);
    frames[i] = f;
  }
}

int LimitGlobalLengths(const HairModel& model, int w, Vec3* x) {
  int count = 0;
  const int base = model.Node(w, 0);
  for (int i = 1; i < model.nnode; ++i) {
    const int n = base + i;
    const Vec3 d = x[n] - x[n - 1];
    const double len = d.norm(), max_len = model.local_length[n];
    if (len > max_len) {
      x[n] = x[n - 1] + d * (max_len / len);
      ++count;
    }
  }
  return count;
}

}  // namespace hairsim
