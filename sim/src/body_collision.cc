// Body collisions: capsules of the local skeleton against head, neck and
// shoulders; the global skeleton is moved so the capsule is outside
// (docs/MODEL.md 4). A global skeleton touching the body while its capsules do
// not is left alone.
#include <algorithm>
#include <cstdint>

#include "collision.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "skeleton.h"

namespace hairsim {

// Most wisps settle in one sweep; a wisp wrapped around a shoulder can need
// several (in the windy collision test 12 keep every capsule within 1e-7 m
// of the body, 10 within 2e-6 m, 8 leave one 0.1 mm inside).
constexpr int kBodySweeps = 12;
// A sweep whose deepest push was under this needs no other, m (a wisp
// draped on the body pushes its capsules back and forth by less every
// sweep; soaked figure 5's keep it sweeping to kBodySweeps).
constexpr double kSettled = 1e-6;

int ResolveBodyContacts(const HairModel& model, const PosedBody& body, int w, HairState* state,
                        Vec3* contact_normal) {
  const MaterialDef& mat = model.material;
  const int base = model.Node(w, 0);
  Vec3* x = &state->x[base];
  Vec3* local = &state->local[base];
  Frame* frame = &state->frame[base];
  int contacts = 0;
  // Nodes [0, placed) have the frame and local node that PlaceNode gives
  // the global nodes as they are now; bit i of `clear` says capsule i
  // (local nodes i-1 and i) tested clear as it is now. Placing or testing
  // again what neither changed would give the same bits, so the sweeps
  // redo only what a push moved.
  int placed = 1;
  uint64_t clear = 0;  // nnode <= 64 (ValidateGroomDef)
  const ScalpPress press{&body, state->wetness.data(), state->radius.data()};
  auto place_through = [&](int i) {
    for (; placed <= i; ++placed) {
      PlaceNode(model, press, base + placed, x + placed, frame + placed, local + placed);
      clear &= ~(uint64_t{3} << placed);
    }
  };
  auto test = [&](int i, double* s) {
    if (clear >> i & 1) return BodyContact{-1.0, Vec3::UnitY()};
    const BodyContact c =
        CapsuleBodyContact(body, local[i - 1], local[i], state->radius[base + i], s);
    if (c.depth <= 0.0) clear |= uint64_t{1} << i;
    return c;
  };
  // Moves x[j] by `delta` keeping the length of segment j: pushes turn
  // segments rather than stretch them (a stretched segment straightens its
  // curl, which would move the capsule again).
  auto move = [&](int j, const Vec3& delta) {
    const double len = (x[j] - x[j - 1]).norm();
    const Vec3 d = x[j] + delta - x[j - 1];
    const double dn = d.norm();
    if (dn > 1e-12) x[j] = x[j - 1] + d * (len / dn);
    placed = std::min(placed, j);
  };
  // Every node placed from the root (the skeleton stage need not have
  // run: volumetric hair-hair reads only the global nodes), then every
  // capsule's bounds at once, and the capsules they do not clear tested in
  // order up to the first that touches: the sweeps start there.
  PlaceRoot(model, state->head_pose, w, state->x.data(), frame, local);
  place_through(model.nnode - 1);
  std::fill(contact_normal + 1, contact_normal + model.nnode, Vec3::Zero());
  clear = CapsulesClearOfBody(body, local, &state->radius[base], 0.0, model.nnode);
  int touching = 1;
  for (double s; touching < model.nnode && test(touching, &s).depth <= 0.0;) ++touching;
  // Sweeps toward the tip until no capsule moved: pushing node i-1 out for
  // capsule i can push capsule i-1 back in, which the next sweep undoes. A
  // sweep starts at the capsule before the first one the last sweep moved:
  // the nodes before it did not move, so their capsules still clear.
  for (int sweep = 0, start = touching; sweep < kBodySweeps && start < model.nnode; ++sweep) {
    int first = model.nnode;  // the first capsule this sweep moves
    double deepest = 0.0;     // the deepest capsule it pushed out, m
    for (int i = start; i < model.nnode; ++i) {
      for (int it = 0; it <= mat.body_iterations; ++it) {
        place_through(i);
        if (it == mat.body_iterations) break;
        double s;
        const BodyContact c = test(i, &s);
        if (c.depth <= 0.0) break;
        // Move the two global nodes in proportion to their weights at the
        // deepest point, so that point moves out by the depth (the root is
        // kinematic, so on the first segment only node 1 moves).
        const double wa = i > 1 ? 1.0 - s : 0.0, wb = i > 1 ? s : std::max(s, 0.1);
        const double k = c.depth / (wa * wa + wb * wb);
        if (i > 1) move(i - 1, c.normal * (k * wa));
        move(i, c.normal * (k * wb));
        if (i > 1 && wa > 0.0) contact_normal[i - 1] = c.normal;
        contact_normal[i] = c.normal;
        first = std::min(first, i);
        deepest = std::max(deepest, c.depth);
      }
    }
    // Pushes under kSettled undo no visible penetration: settled.
    start = first < model.nnode && deepest > kSettled ? std::max(1, first - 1) : model.nnode;
  }
  for (int i = 1; i < model.nnode; ++i) contacts += contact_normal[i].squaredNorm() > 0.0;
  return contacts;
}

double MaxBodyPenetration(const HairModel& model, const HairState& state) {
  double worst = -1e30;
  const PosedBody body(model.body, state.head_pose);
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      double s;
      const BodyContact c =
          CapsuleBodyContact(body, state.local[n - 1], state.local[n], state.radius[n], &s);
      worst = std::max(worst, c.depth);
    }
  return worst;
}

}  // namespace hairsim
