#include "hairsim/sim/strand_export.h"

#include <algorithm>

#include "hairsim/sim/geometry.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {

size_t ExportedPointCount(const HairModel& model, StrandSource source, int subdivisions) {
  if (source == StrandSource::kSkeletons)
    return static_cast<size_t>(model.nwisp) * static_cast<size_t>(model.nnode);
  const size_t vps = static_cast<size_t>(model.nnode - 1) * std::max(1, subdivisions) + 1;
  return static_cast<size_t>(model.nwisp) * static_cast<size_t>(model.nstrand + model.nchild) * vps;
}

namespace {

void Rendered(const HairModel& model, const HairState& state, int subdivisions, ThreadPool* pool,
              StrandSet* out) {
  StrandGeometry g;
  BuildStrandGeometry(model, state, subdivisions, pool, &g);
  const size_t vps = static_cast<size_t>(g.verts_per_strand);
  out->points_per_strand.assign(g.strand_count, g.verts_per_strand);
  out->position = std::move(g.position);
  out->thickness.resize(static_cast<size_t>(g.strand_count) * vps);
  out->color.resize(3 * out->thickness.size());
  for (int s = 0; s < g.strand_count; ++s)
    for (size_t v = 0; v < vps; ++v) {
      const size_t p = s * vps + v;
      out->thickness[p] = 2.0f * g.radius[s];
      for (int c = 0; c < 3; ++c) out->color[3 * p + c] = g.color[3 * s + c];
    }
}

void Skeletons(const HairModel& model, const HairState& state, StrandSet* out) {
  out->points_per_strand.assign(model.nwisp, model.nnode);
  out->position.resize(3 * static_cast<size_t>(model.NodeCount()));
  out->thickness.resize(model.NodeCount());
  for (int n = 0; n < model.NodeCount(); ++n) {
    for (int c = 0; c < 3; ++c) out->position[3 * n + c] = static_cast<float>(state.x[n][c]);
    out->thickness[n] = static_cast<float>(2.0 * state.radius[n]);
  }
}

}  // namespace

void ExportStrandSet(const HairModel& model, const HairState& state, StrandSource source,
                     int subdivisions, ThreadPool* pool, StrandSet* out) {
  *out = StrandSet{};
  if (source == StrandSource::kSkeletons)
    Skeletons(model, state, out);
  else
    Rendered(model, state, subdivisions, pool, out);
}

}  // namespace hairsim
