// Hair-hair collisions, the response (docs/MODEL.md 4): orientation dependent,
// to the pairs the grid (hair_grid.cc) found.
#include <algorithm>
#include <cmath>

#include "collision.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"

namespace hairsim {

namespace {

// What a pair's correction reads, as plain arrays (node-indexed).
struct PairInputs {
  const Vec3 *local, *v, *tangent;
  const double* radius;
  double separation, parallel_damping, dt;
};

// The correction of one pair (displacement of section a's side, m; b's side
// gets its negative), or false when the two do not touch.
[[gnu::always_inline]] inline bool PairCorrection(const PairInputs& in, const SectionPair& sp,
                                                  Vec3* da) {
  const int a = sp.a, b = sp.b;
  const double overlap = in.radius[a] + in.radius[b] - sp.distance;
  if (overlap <= 0.0) return false;
  const Vec3* L = in.local;
  const Vec3* V = in.v;
  const Vec3 pa = L[a - 1] + sp.s * (L[a] - L[a - 1]);
  const Vec3 pb = L[b - 1] + sp.t * (L[b] - L[b - 1]);
  const Vec3 &ta = in.tangent[a], &tb = in.tangent[b];
  Vec3 n = pa - pb;
  if (sp.distance > 1e-9) {
    n /= sp.distance;
  } else {
    n = ta.cross(tb);
    n = n.squaredNorm() > 1e-12 ? Vec3(n.normalized()) : ta.unitOrthogonal();
  }
  const double c = std::min(1.0, std::abs(ta.dot(tb)));  // 1: parallel, 0: crossing
  const double crossing = std::sqrt(1.0 - c * c);
  // Crossing sections separate; parallel ones mostly slide together.
  const double push = 0.5 * in.separation * overlap * (0.25 + 0.75 * crossing);
  const Vec3 va = V[a - 1] + sp.s * (V[a] - V[a - 1]);
  const Vec3 vb = V[b - 1] + sp.t * (V[b] - V[b - 1]);
  const Vec3 vrel = va - vb;
  const double vn = vrel.dot(n);
  Vec3 dva = -in.parallel_damping * c * 0.5 * (vrel - vn * n);
  if (vn < 0.0) dva -= 0.5 * vn * n;  // stop approaching
  // Velocity changes enter as displacements over the step.
  dva *= in.dt;
  *da = push * n + dva;
  return true;
}

// Where corrections are added (node-indexed).
struct CorrectionSums {
  Vec3* dx;
  int* count;
  const uint8_t* movable;
};

// Each node gets its weight's share of a pair's correction and counts the
// contact if that weight is positive and the node may move. Without
// branches: s and t sit on 0 or 1 for many pairs, which no predictor
// guesses, and a zero weight adds only a zero (a section's far node is never
// a root).
[[gnu::always_inline]] inline void AddCorrection(const CorrectionSums& out, const SectionPair& sp,
                                                 const Vec3& da) {
  auto add = [&](int node, double weight, const Vec3& d) {
    out.dx[node] += weight * d;
    out.count[node] += (weight > 0.0) & out.movable[node];
  };
  add(sp.a - 1, 1.0 - sp.s, da);
  add(sp.a, sp.s, da);
  add(sp.b - 1, 1.0 - sp.t, -da);
  add(sp.b, sp.t, -da);
}

}  // namespace

int ResolveHairContacts(const HairModel& model, const std::vector<SectionPair>& pairs, double dt,
                        ThreadPool* pool, HairContactScratch* scratch, HairState* state) {
  const MaterialDef& mat = model.material;
  const int nn = model.NodeCount();
  HairContactScratch& w = *scratch;
  w.dx.assign(nn, Vec3::Zero());
  w.count.assign(nn, 0);
  // Per section (by its far node), once a step rather than once for each
  // of the ~20 pairs it is in: unit tangent and mean radius. And per node,
  // whether contacts may move it: not a root, which is kinematic (a table:
  // a division per pair cost as much as the pair's square roots).
  w.tangent.resize(nn);
  w.radius.resize(nn);
  w.movable.assign(nn, 1);
  const auto& L = state->local;
  for (int wi = 0; wi < model.nwisp; ++wi) {
    w.movable[model.Node(wi, 0)] = 0;
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(wi, i);
      w.tangent[n] = (L[n] - L[n - 1]).normalized();
      w.radius[n] = 0.5 * (state->radius[n] + state->radius[n - 1]);
    }
  }
  const PairInputs in{L.data(),
                      state->v.data(),
                      w.tangent.data(),
                      w.radius.data(),
                      mat.hair_separation,
                      mat.hair_parallel_damping,
                      dt};
  const CorrectionSums out{w.dx.data(), w.count.data(), w.movable.data()};
  int contacts = 0;
  if (pool == nullptr || pool->threads() <= 1) {
    for (const SectionPair& sp : pairs) {
      Vec3 da;
      if (PairCorrection(in, sp, &da)) ++contacts, AddCorrection(out, sp, da);
    }
  } else {
    // The corrections in parallel, each into its pair's slot, then added in
    // list order: the same sums as on one thread.
    const int np = static_cast<int>(pairs.size());
    w.pair_da.resize(np);
    w.pair_touch.resize(np);
    ParallelFor(pool, np, [&](int begin, int end, int) {
      for (int k = begin; k < end; ++k)
        w.pair_touch[k] = PairCorrection(in, pairs[k], &w.pair_da[k]);
    });
    for (int k = 0; k < np; ++k)
      if (w.pair_touch[k]) ++contacts, AddCorrection(out, pairs[k], w.pair_da[k]);
  }
  // Average the corrections of nodes in several contacts (Jacobi style), so
  // dense hair does not overshoot.
  for (int n = 0; n < nn; ++n)
    if (w.count[n] > 0) state->x[n] += w.dx[n] / w.count[n];
  return contacts;
}

}  // namespace hairsim
