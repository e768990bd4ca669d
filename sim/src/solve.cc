// The implicit solve (see solve.h): force assembly, then block Thomas
// elimination per wisp.
#include "solve.h"

#include "forces.h"
#include "hairsim/sim/body.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"
#include "skeleton.h"

namespace hairsim {

void SolverScratch::Resize(int nn) {
  force.resize(nn);
  k_diag.resize(nn);
  k_lower.resize(nn);
  d_diag.resize(nn);
  d_lower.resize(nn);
  bond_force.resize(nn);
  bond_k.resize(nn);
  c_inv.resize(nn);
  y.resize(nn);
}

namespace {

// Stiffness multipliers of a segment from the substances on its two nodes.
struct SegmentFactors {
  double klen = 1.0, bend = 1.0;
};
SegmentFactors Factors(const MaterialDef& mat, const HairState& s, int n) {
  const double f = 0.5 * (s.wetness[n] + s.wetness[n - 1]);
  const double g =
      0.5 * (s.fixative[n] * s.fix_strength[n] + s.fixative[n - 1] * s.fix_strength[n - 1]);
  SegmentFactors out;
  out.klen = (1.0 + (mat.wet_klen_factor - 1.0) * f) * (1.0 + (mat.fixative_klen_factor - 1.0) * g);
  out.bend = (1.0 + (mat.wet_bend_factor - 1.0) * f) * (1.0 + (mat.fixative_bend_factor - 1.0) * g);
  return out;
}

// Bond springs, serially in bond order: force and self-stiffness per node.
void BondForces(const HairState& s, SolverScratch* w) {
  std::fill(w->bond_force.begin(), w->bond_force.end(), Vec3::Zero());
  std::fill(w->bond_k.begin(), w->bond_k.end(), Mat3::Zero());
  for (const Bond& b : s.bonds) {
    const SegmentForce f = StretchSpring(s.x[b.a] - s.x[b.b], b.rest_length, b.stiffness, true);
    w->bond_force[b.a] += f.force;
    w->bond_force[b.b] -= f.force;
    w->bond_k[b.a] += f.jacobian;
    w->bond_k[b.b] += f.jacobian;
  }
}

// Forces and Jacobians of wisp w at the step's start.
// `body` is the body as posed at the step's start, or null without body
// collisions.
void WispForces(const HairModel& model, const HairState& s, const AirField& air, int w,
                const PosedBody* body, SolverScratch* ws) {
  const MaterialDef& mat = model.material;
  const int base = model.Node(w, 0);
  const double wet_drag = 1.0 / std::sqrt(static_cast<double>(model.nstrand));
  air.SampleMany(&s.x[base], model.nnode, &ws->force[base]);  // the air's velocity, for now
  for (int i = 0; i < model.nnode; ++i) {
    const int n = base + i;
    // Air drag goes with the width the wind sees: n separate strands dry,
    // one clump sqrt(n) strands wide when wet (decision, after docs/MODEL.md 3).
    const double drag = model.drag[n] * (1.0 - s.wetness[n] * (1.0 - wet_drag));
    ws->force[n] = s.mass[n] * s.env.gravity + drag * (ws->force[n] - s.v[n]) + ws->bond_force[n];
    ws->k_diag[n] = ws->bond_k[n];
    ws->k_lower[n].setZero();
    ws->d_diag[n] = drag;
    ws->d_lower[n] = 0.0;
  }
  for (int i = 1; i < model.nnode; ++i) {
    const int n = base + i;
    const Vec3 d = s.x[n] - s.x[n - 1];
    const SegmentFactors k = Factors(mat, s, n);
    const Frame ref = BendReferenceFrame(s.frame[n - 1], model.rest_bend_frame[n]);
    const SegmentForce st =
        StretchSpring(d, model.rest_global_length[n], model.stretch_stiffness[n] * k.klen, true);
    const SegmentForce be = BendSpring(d, ref, model.bend_stiffness[n] * k.bend, true);
    const Vec3 f = st.force + be.force;
    const Mat3 h = st.jacobian + be.jacobian;
    ws->force[n] += f;
    ws->force[n - 1] -= f;
    ws->k_diag[n] += h;
    ws->k_diag[n - 1] += h;
    ws->k_lower[n] = -h;
    // Damping of the relative velocity along the segment's two nodes.
    const double c = mat.segment_damping * model.nstrand;
    ws->d_diag[n] += c;
    ws->d_diag[n - 1] += c;
    ws->d_lower[n] = c;
  }
  if (body == nullptr) return;
  // Wet adhesion (MaterialDef::wet_adhesion): a damped spring onto the
  // head for wet nodes within reach of the scalp (above the ear line).
  if (mat.wet_adhesion > 0.0)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = base + i;
      if (!(s.wetness[n] > 0.0) || !AboveEarLine(*body, s.x[n])) continue;
      Vec3 normal;
      const double h =
          HeadSignedDistance(*body, s.x[n], &normal) - WetAdhesionRest(mat, s.radius[n]);
      if (!(h > 0.0 && h < mat.wet_adhesion_reach)) continue;
      // Metres of strand the node carries: its span, each strand.
      const double film = s.wetness[n] * RestSpan(model, n) * model.nstrand;
      const double k = mat.wet_adhesion * film;
      ws->force[n] -= k * h * normal;
      ws->k_diag[n] -= k * (normal * normal.transpose());
      ws->d_diag[n] += mat.wet_adhesion_damping * film;
    }
  // Body contacts in the solve: a stiff one-sided spring along the contact
  // normal on the far node of each local capsule touching the body.
  const double kc = mat.body_contact_stiffness * model.nstrand;
  const uint64_t clear = CapsulesClearOfBody(*body, &s.local[base], &s.radius[base],
                                             mat.body_contact_margin, model.nnode);
  for (int i = 1; i < model.nnode; ++i) {
    if (clear >> i & 1) continue;
    const int n = base + i;
    double sp;
    const BodyContact c = CapsuleBodyContact(*body, s.local[n - 1], s.local[n],
                                             s.radius[n] + mat.body_contact_margin, &sp);
    if (c.depth <= 0.0) continue;
    const double pen = std::max(0.0, c.depth - mat.body_contact_margin);
    ws->force[n] += kc * pen * c.normal;
    ws->k_diag[n] -= kc * (c.normal * c.normal.transpose());
    ws->d_diag[n] += mat.body_contact_damping * model.nstrand;
  }
}

// The system's blocks s I - hh K: the diagonal (m + h d) I - h^2 K_ii and
// the off-diagonal -h d_lower I - h^2 K_lower, entry by entry as the
// expressions with Mat3::Identity() round them (their zeros' signs
// included), without multiplying by the identity's nine entries.
Mat3 Block(double s, double hh, const Mat3& k) {
  const double zero = s * 0.0;
  Mat3 a;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) a(r, c) = (r == c ? s : zero) - hh * k(r, c);
  return a;
}

// Linearised backward Euler for wisps [w0, w1) (Baraff-Witkin):
// (M - h D - h^2 K) dv = h (f + h K v), solved per wisp by block Thomas
// elimination. The root is kinematic: it moves to its posed position
// `target` with velocity v0. Each elimination step waits on the one
// before, so node i of every wisp in the group is eliminated before node
// i + 1 of any: the wisps' chains run side by side. The same bits as one
// wisp at a time. At most kSideBySide wisps: four chains fill the core's
// reorder window (BM_Solve: two or eight are 3-5% slower).
constexpr int kSideBySide = 4;
void SolveWisps(const HairModel& model, const HeadPose& target, double h, SolverScratch* ws,
                HairState* s, int w0, int w1) {
  const int nn = model.nnode;
  const int count = w1 - w0;
  Vec3 root[kSideBySide], dv0[kSideBySide], next_dv[kSideBySide];
  for (int j = 0; j < count; ++j) {
    const int base = model.Node(w0 + j, 0);
    root[j] = target.Apply(model.root_position[w0 + j]);
    const Vec3 v0 = (root[j] - s->x[base]) / h;
    dv0[j] = v0 - s->v[base];  // the root's velocity change, prescribed
    s->v[base] = v0;
    next_dv[j] = Vec3::Zero();
  }
  auto kv = [&](int n, int i) {  // (K v)_i over the free nodes and the moving root
    Vec3 r = ws->k_diag[n] * s->v[n];
    r += ws->k_lower[n] * s->v[n - 1];
    if (i + 1 < nn) r += ws->k_lower[n + 1] * s->v[n + 1];
    return r;
  };
  // Forward elimination.
  for (int i = 1; i < nn; ++i)
    for (int j = 0; j < count; ++j) {
      const int n = model.Node(w0 + j, i);
      Mat3 a = Block(s->mass[n] + h * ws->d_diag[n], h * h, ws->k_diag[n]);
      Vec3 b = h * (ws->force[n] + h * kv(n, i));
      if (i == 1) b += h * ws->d_lower[n] * dv0[j];  // damping towards the moving root
      if (i > 1) {
        // Off-diagonal block A_(i,i-1) = -h D_lower - h^2 K_lower (symmetric).
        const Mat3 l = Block(-h * ws->d_lower[n], h * h, ws->k_lower[n]);
        const Mat3 wm = l * ws->c_inv[n - 1];
        a -= wm * l;
        b -= wm * ws->y[n - 1];
      }
      ws->c_inv[n] = a.inverse();
      ws->y[n] = b;
    }
  // Back substitution.
  for (int i = nn - 1; i >= 1; --i)
    for (int j = 0; j < count; ++j) {
      const int n = model.Node(w0 + j, i);
      Vec3 rhs = ws->y[n];
      if (i + 1 < nn) {
        const Mat3 l = Block(-h * ws->d_lower[n + 1], h * h, ws->k_lower[n + 1]);
        rhs -= l * next_dv[j];
      }
      next_dv[j] = ws->c_inv[n] * rhs;
      s->v[n] += next_dv[j];
    }
  // The position update; global segments never exceed the local length.
  for (int j = 0; j < count; ++j) {
    const int base = model.Node(w0 + j, 0);
    s->x[base] = root[j];
    for (int i = 1; i < nn; ++i) s->x[base + i] += h * s->v[base + i];
    LimitGlobalLengths(model, w0 + j, s->x.data());
  }
}

}  // namespace

void AssembleForces(const HairModel& model, const HairState& state, bool body, ThreadPool* pool,
                    SolverScratch* scratch) {
  scratch->Resize(model.NodeCount());
  BondForces(state, scratch);
  const AirField air = MakeAirField(state.env, state.time);
  const PosedBody posed(model.body, state.head_pose);
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    for (int w = begin; w < end; ++w)
      WispForces(model, state, air, w, body ? &posed : nullptr, scratch);
  });
}

void SolveImplicit(const HairModel& model, double h, ThreadPool* pool, SolverScratch* scratch,
                   HairState* state) {
  const HeadPose target = state->head_target;
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    for (int w = begin; w < end; w += kSideBySide)
      SolveWisps(model, target, h, scratch, state, w, std::min(end, w + kSideBySide));
  });
  state->head_pose = target;
}

}  // namespace hairsim
