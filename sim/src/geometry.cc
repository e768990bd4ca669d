#include "hairsim/sim/geometry.h"

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"

namespace hairsim {

void BuildStrandGeometry(const HairModel& model, const HairState& state, int subdivisions,
                         ThreadPool* pool, StrandGeometry* out) {
  subdivisions = std::max(1, subdivisions);
  const int nn = model.nnode;
  const int vps = (nn - 1) * subdivisions + 1;
  out->strand_count = model.nwisp * model.nstrand;
  out->strands_per_wisp = model.nstrand;
  out->verts_per_strand = vps;
  const size_t nv = static_cast<size_t>(out->strand_count) * vps;
  out->position.resize(nv * 3);
  out->wetness.resize(nv);
  out->radius.assign(out->strand_count, static_cast<float>(model.material.strand_radius));
  out->color.resize(static_cast<size_t>(out->strand_count) * 3);

  // The uniform Catmull-Rom weights of p0..p3 at t = j / subdivisions.
  std::vector<double> basis(4 * (subdivisions + 1));
  for (int j = 0; j <= subdivisions; ++j) {
    const double t = static_cast<double>(j) / subdivisions, t2 = t * t, t3 = t2 * t;
    basis[4 * j + 0] = 0.5 * (-t + 2.0 * t2 - t3);
    basis[4 * j + 1] = 0.5 * (2.0 - 5.0 * t2 + 3.0 * t3);
    basis[4 * j + 2] = 0.5 * (t + 4.0 * t2 - 3.0 * t3);
    basis[4 * j + 3] = 0.5 * (-t2 + t3);
  }
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    std::vector<Vec3> normal(nn), binormal(nn), ctrl(nn + 2);
    for (int w = begin; w < end; ++w) {
      const int base = model.Node(w, 0);
      const Vec3* L = &state.local[base];
      // Cross-section frames along the local skeleton: tangent from the
      // neighbouring nodes, normal transported from the root frame.
      Frame f = state.frame[base];
      for (int i = 0; i < nn; ++i) {
        Vec3 t = (L[std::min(i + 1, nn - 1)] - L[std::max(i - 1, 0)]);
        t = t.squaredNorm() > 1e-18 ? Vec3(t.normalized()) : f.t;
        f = TransportFrame(f, t);
        normal[i] = f.u;
        binormal[i] = f.v;
      }
      for (int k = 0; k < model.nstrand; ++k) {
        const size_t sk = static_cast<size_t>(w) * model.nstrand + k;
        const Eigen::Vector2d o = model.strand_offset[sk];
        for (int i = 0; i < nn; ++i)
          ctrl[i + 1] = L[i] + state.radius[base + i] * (o.x() * normal[i] + o.y() * binormal[i]);
        ctrl[0] = 2.0 * ctrl[1] - ctrl[2];  // reflected end points
        ctrl[nn + 1] = 2.0 * ctrl[nn] - ctrl[nn - 1];
        for (int a = 0; a < 3; ++a)
          out->color[sk * 3 + a] = static_cast<float>(model.strand_color[sk][a]);
        size_t vi = sk * vps;
        for (int i = 0; i < nn - 1; ++i)
          for (int j = 0; j < subdivisions || (i == nn - 2 && j == subdivisions); ++j, ++vi) {
            const double* b = &basis[4 * j];
            const Vec3 p =
                b[0] * ctrl[i] + b[1] * ctrl[i + 1] + b[2] * ctrl[i + 2] + b[3] * ctrl[i + 3];
            for (int a = 0; a < 3; ++a) out->position[vi * 3 + a] = static_cast<float>(p[a]);
            const double t = static_cast<double>(j) / subdivisions;
            out->wetness[vi] =
                static_cast<float>(Lerp(state.wetness[base + i], state.wetness[base + i + 1], t));
          }
      }
    }
  });
}

}  // namespace hairsim
