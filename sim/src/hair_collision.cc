// Hair-hair collisions, the response (MODEL.md 4): orientation dependent,
// to the pairs the grid (hair_grid.cc) found.
#include <algorithm>
#include <cmath>

#include "hairsim/sim/collision.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {

int ResolveHairContacts(const HairModel& model, const std::vector<SectionPair>& pairs, double dt,
                        HairContactScratch* scratch, HairState* state) {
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
  const auto& V = state->v;
  for (int wi = 0; wi < model.nwisp; ++wi) {
    w.movable[model.Node(wi, 0)] = 0;
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(wi, i);
      w.tangent[n] = (L[n] - L[n - 1]).normalized();
      w.radius[n] = 0.5 * (state->radius[n] + state->radius[n - 1]);
    }
  }
  Vec3* dx = w.dx.data();
  int* count = w.count.data();
  const uint8_t* movable = w.movable.data();
  int contacts = 0;
  for (const SectionPair& sp : pairs) {
    const int a = sp.a, b = sp.b;
    const double overlap = w.radius[a] + w.radius[b] - sp.distance;
    if (overlap <= 0.0) continue;
    ++contacts;
    const Vec3 pa = L[a - 1] + sp.s * (L[a] - L[a - 1]);
    const Vec3 pb = L[b - 1] + sp.t * (L[b] - L[b - 1]);
    const Vec3 &ta = w.tangent[a], &tb = w.tangent[b];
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
    const double push = 0.5 * mat.hair_separation * overlap * (0.25 + 0.75 * crossing);
    const Vec3 va = V[a - 1] + sp.s * (V[a] - V[a - 1]);
    const Vec3 vb = V[b - 1] + sp.t * (V[b] - V[b - 1]);
    const Vec3 vrel = va - vb;
    const double vn = vrel.dot(n);
    Vec3 dva = -mat.hair_parallel_damping * c * 0.5 * (vrel - vn * n);
    if (vn < 0.0) dva -= 0.5 * vn * n;  // stop approaching
    // Velocity changes enter as displacements over the step.
    dva *= dt;
    // Each node gets its weight's share and counts the contact if that
    // weight is positive and the node may move. Without branches: s and t
    // sit on 0 or 1 for many pairs, which no predictor guesses, and a zero
    // weight adds only a zero (a section's far node is never a root).
    auto add = [&](int node, double weight, const Vec3& d) {
      dx[node] += weight * d;
      count[node] += (weight > 0.0) & movable[node];
    };
    const Vec3 da = push * n + dva;
    add(a - 1, 1.0 - sp.s, da);
    add(a, sp.s, da);
    add(b - 1, 1.0 - sp.t, -da);
    add(b, sp.t, -da);
  }
  // Average the corrections of nodes in several contacts (Jacobi style), so
  // dense hair does not overshoot.
  for (int n = 0; n < nn; ++n)
    if (count[n] > 0) state->x[n] += dx[n] / count[n];
  return contacts;
}

}  // namespace hairsim
