// Hair-hair collisions, the response (MODEL.md 4): orientation dependent,
// to the pairs the grid (hair_grid.cc) found.
#include <algorithm>
#include <cmath>

#include "hairsim/sim/collision.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {

int ResolveHairContacts(const HairModel& model, const std::vector<SectionPair>& pairs, double dt,
                        HairState* state) {
  const MaterialDef& mat = model.material;
  const int nn = model.NodeCount();
  std::vector<Vec3> dx(nn, Vec3::Zero());
  std::vector<int> count(nn, 0);
  // Whether a section's near node is its wisp's root (kinematic), per node
  // (a table: a division per pair cost as much as the pair's square roots).
  std::vector<uint8_t> root_near(nn, 0);
  for (int w = 0; w < model.nwisp; ++w) root_near[model.Node(w, 1)] = 1;
  const auto& L = state->local;
  const auto& V = state->v;
  // Unit tangent of each section (by its far node), once per section
  // rather than once per pair it is in (~20).
  std::vector<Vec3> tangent(nn, Vec3::Zero());
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      tangent[n] = (L[n] - L[n - 1]).normalized();
    }
  int contacts = 0;
  for (const SectionPair& sp : pairs) {
    const int a = sp.a, b = sp.b;
    const double ra = 0.5 * (state->radius[a] + state->radius[a - 1]);
    const double rb = 0.5 * (state->radius[b] + state->radius[b - 1]);
    const double overlap = ra + rb - sp.distance;
    if (overlap <= 0.0) continue;
    ++contacts;
    const Vec3 pa = L[a - 1] + sp.s * (L[a] - L[a - 1]);
    const Vec3 pb = L[b - 1] + sp.t * (L[b] - L[b - 1]);
    const Vec3 &ta = tangent[a], &tb = tangent[b];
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
    auto add = [&](int node, double weight, const Vec3& d) {
      if (weight <= 0.0) return;
      dx[node] += weight * d;
      ++count[node];
    };
    // Roots are kinematic: a section's near node is a root when the section
    // is its wisp's first (a section's far node never is).
    const Vec3 da = push * n + dva;
    if (!root_near[a]) add(a - 1, 1.0 - sp.s, da);
    add(a, sp.s, da);
    if (!root_near[b]) add(b - 1, 1.0 - sp.t, -da);
    add(b, sp.t, -da);
  }
  // Average the corrections of nodes in several contacts (Jacobi style), so
  // dense hair does not overshoot.
  for (int n = 0; n < nn; ++n)
    if (count[n] > 0) state->x[n] += dx[n] / count[n];
  return contacts;
}

}  // namespace hairsim
