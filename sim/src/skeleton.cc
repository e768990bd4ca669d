#include "hairsim/sim/skeleton.h"

#include "hairsim/sim/model.h"

namespace hairsim {

void ComputeWispFrames(const HairModel& model, const HeadPose& pose, int w, const Vec3* x,
                       Frame* frames) {
  const Frame& r = model.root_frame[w];
  frames[0].t = pose.rotation * r.t;
  frames[0].u = pose.rotation * r.u;
  frames[0].v = pose.rotation * r.v;
  const int base = model.Node(w, 0);
  for (int i = 1; i < model.nnode; ++i) {
    const Vec3 d = x[base + i] - x[base + i - 1];
    const double len = d.norm();
    // A collapsed segment keeps its parent's direction.
    const Vec3 t = len > 1e-12 ? Vec3(d / len) : frames[i - 1].t;
    frames[i] = TransportFrame(frames[i - 1], t);
  }
}

void ComputeLocalSkeleton(const HairModel& model, int w, const Vec3* x, const Frame* frames,
                          Vec3* local) {
  const int base = model.Node(w, 0);
  local[0] = x[base];
  for (int i = 1; i < model.nnode; ++i) {
    const int n = base + i;
    const Vec3 seg = x[n] - x[n - 1];
    const double d = LocalOffset(model.local_length[n], seg.norm());
    const double psi = model.style_angle[n];
    local[i] = local[i - 1] + seg + d * (std::cos(psi) * frames[i].u + std::sin(psi) * frames[i].v);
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
