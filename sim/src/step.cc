// The step: named stages, each timed into StepProfile (see step.h).
#include "hairsim/sim/step.h"

#include <chrono>

#include "hair_volume.h"
#include "hairsim/sim/body.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/substances.h"
#include "hairsim/sim/thread_pool.h"
#include "skeleton.h"
#include "workspace.h"

namespace hairsim {

const char* StageName(Stage stage) {
  switch (stage) {
    case Stage::kSubstances:
      return "substances";
    case Stage::kForces:
      return "forces";
    case Stage::kSolve:
      return "solve";
    case Stage::kLocalSkeleton:
      return "local_skeleton";
    case Stage::kHairCollision:
      return "hair_collision";
    case Stage::kBodyCollision:
      return "body_collision";
    case Stage::kBonds:
      return "bonds";
    case Stage::kCount:
      break;
  }
  return "?";
}

void StepProfile::Accumulate(const StepProfile& o) {
  for (int k = 0; k < kStageCount; ++k) stage_ms[k] += o.stage_ms[k];
  total_ms += o.total_ms;
  hair_contacts += o.hair_contacts;
  body_contacts += o.body_contacts;
  bonds_broken += o.bonds_broken;
  bonds = o.bonds;
}

StepWorkspace::StepWorkspace(int threads)
    : pool_(std::make_unique<ThreadPool>(threads)), scratch_(std::make_unique<Scratch>()) {}
StepWorkspace::~StepWorkspace() = default;

Status ValidateStepOptions(const StepOptions& o) {
  if (!std::isfinite(o.dt) || o.dt <= 0.0 || o.dt > 0.1)
    return InvalidArgument("dt: must be in (0, 0.1] s");
  return Status::Ok();
}

namespace {

using Clock = std::chrono::steady_clock;

class StageTimer {
 public:
  StageTimer(StepProfile* p, Stage s) : p_(p), s_(s), t0_(Clock::now()) {}
  ~StageTimer() {
    p_->stage_ms[static_cast<int>(s_)] +=
        std::chrono::duration<double, std::milli>(Clock::now() - t0_).count();
  }

 private:
  StepProfile* p_;
  Stage s_;
  Clock::time_point t0_;
};

// The velocity of every free node is its displacement over the step, so
// the corrections after the solve (length limit, hair and body contacts)
// leave no phantom velocity behind. Body contacts are inelastic with
// friction: no velocity into the body, part of the tangential one removed.
void UpdateVelocities(const HairModel& model, double h, const std::vector<Vec3>& x_start,
                      const std::vector<Vec3>& contact_normal, HairState* s) {
  const double keep = 1.0 - model.material.body_friction, inv_h = 1.0 / h;
  for (int n = 0; n < model.NodeCount(); ++n) {
    if (n % model.nnode == 0) continue;  // roots: set by the solve
    Vec3 v = (s->x[n] - x_start[n]) * inv_h;
    const Vec3& cn = contact_normal[n];
    if (cn.squaredNorm() > 0.0) {
      const double vn = v.dot(cn);
      v = (v - vn * cn) * keep + std::max(0.0, vn) * cn;
    }
    s->v[n] = v;
  }
}

void RecomputeSkeletons(const HairModel& model, ThreadPool* pool, HairState* s) {
  const PosedBody body(model.body, s->head_pose);
  const ScalpPress press{&body, s->wetness.data(), s->radius.data()};
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    for (int w = begin; w < end; ++w) {
      const int base = model.Node(w, 0);
      ComputeSkeletons(model, s->head_pose, press, w, s->x.data(), &s->frame[base],
                       &s->local[base]);
    }
  });
}

// The state at the step's start, kept in the workspace.
void SaveStart(const HairState& s, StepWorkspace::Scratch* ws) {
  ws->x_start = s.x;
  ws->v_start = s.v;
  ws->wetness_start = s.wetness;
  ws->fixative_start = s.fixative;
}

// Puts the state back as it was at the step's start, for a step that fails.
void RestoreStart(const HairModel& model, const StepWorkspace::Scratch& ws, const HeadPose& pose,
                  HairState* s) {
  s->x = ws.x_start;
  s->v = ws.v_start;
  s->wetness = ws.wetness_start;
  s->fixative = ws.fixative_start;
  s->head_pose = pose;
  UpdateDerived(model, s);
}

// Drying and washing-out; radius and mass follow wetness and fixative.
void SubstanceStage(const HairModel& model, double h, HairState* s) {
  UpdateSubstances(model, h, s);
  UpdateSubstanceDerived(model, s);
}

// Pairwise: broad phase and response; volumetric: the density grid's
// friction and volume. Then the length limit again. False when more than
// max_hair_pairs sections touch (pairwise; nothing moved).
bool HairCollisionStage(const HairModel& model, const StepOptions& options, ThreadPool* pool,
                        StepWorkspace::Scratch* ws, HairState* s, StepProfile* prof) {
  if (model.material.hair_interaction == HairInteraction::kVolumetric) {
    prof->hair_contacts =
        ResolveHairVolume(model, options.dt, ws->x_start, pool, &ws->volume, s).dense_cells;
  } else {
    if (!FindSectionPairs(model, *s, 1.0, &ws->grid, pool, &ws->pairs, options.max_hair_pairs))
      return false;
    prof->hair_contacts = ResolveHairContacts(model, ws->pairs, options.dt, pool, &ws->contacts, s);
  }
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    for (int w = begin; w < end; ++w) LimitGlobalLengths(model, w, s->x.data());
  });
  return true;
}

// Capsules pushed out of the body, then every velocity from the step's
// displacement. Wisps go out in blocks of 16 as threads free up: the cost
// is in the wisps that touch the body (up to twelve sweeps each,
// body_collision.cc), and they sit together in the wisp order.
void BodyCollisionStage(const HairModel& model, const StepOptions& options, ThreadPool* pool,
                        StepWorkspace::Scratch* ws, HairState* s, StepProfile* prof) {
  ws->contact_normal.resize(model.NodeCount());
  if (options.body_collisions) {
    std::vector<int> contacts(model.nwisp, 0);
    const PosedBody body(model.body, s->head_pose);
    ParallelForBlocks(pool, model.nwisp, 16, [&](int begin, int end, int) {
      for (int w = begin; w < end; ++w)
        contacts[w] = ResolveBodyContacts(model, body, w, s, &ws->contact_normal[model.Node(w, 0)]);
    });
    for (int c : contacts) prof->body_contacts += c;
  } else {
    std::fill(ws->contact_normal.begin(), ws->contact_normal.end(), Vec3::Zero());
    RecomputeSkeletons(model, pool, s);
  }
  UpdateVelocities(model, options.dt, ws->x_start, ws->contact_normal, s);
}

// The first node whose position or velocity is not finite, or -1.
int FirstDivergedNode(const HairState& s) {
  for (size_t n = 0; n < s.x.size(); ++n)
    if (!s.x[n].allFinite() || !s.v[n].allFinite()) return static_cast<int>(n);
  return -1;
}

}  // namespace

Status Step(const HairModel& model, const StepOptions& options, StepWorkspace* workspace,
            HairState* state, StepProfile* profile) {
  if (Status st = ValidateStepOptions(options); !st.ok()) return st;
  if (static_cast<int>(state->x.size()) != model.NodeCount())
    return {StatusCode::kFailedPrecondition, "state: does not belong to this model"};
  StepProfile local_profile;
  StepProfile* prof = profile != nullptr ? profile : &local_profile;
  *prof = StepProfile{};
  const auto t_start = Clock::now();
  const double h = options.dt;
  ThreadPool* pool = workspace->pool();
  StepWorkspace::Scratch* ws = workspace->scratch();
  const HeadPose pose_start = state->head_pose;
  SaveStart(*state, ws);

  {
    StageTimer t(prof, Stage::kSubstances);
    SubstanceStage(model, h, state);
  }
  {
    StageTimer t(prof, Stage::kForces);
    AssembleForces(model, *state, options.body_collisions, pool, &ws->solver);
  }
  {
    StageTimer t(prof, Stage::kSolve);
    SolveImplicit(model, h, pool, &ws->solver, state);
  }
  // Pairwise hair contacts are the only reader of the skeleton between
  // the solve and the body stage, which places it again (with body
  // collisions) or recomputes it (without).
  if (options.hair_collisions && model.material.hair_interaction == HairInteraction::kPairwise) {
    StageTimer t(prof, Stage::kLocalSkeleton);
    RecomputeSkeletons(model, pool, state);
  }
  if (options.hair_collisions) {
    StageTimer t(prof, Stage::kHairCollision);
    if (!HairCollisionStage(model, options, pool, ws, state, prof)) {
      RestoreStart(model, *ws, pose_start, state);
      return {StatusCode::kResourceExhausted,
              "hair_collision: more than " + std::to_string(options.max_hair_pairs) +
                  " section pairs touch (too dense a groom: fewer, thinner or shorter wisps, "
                  "or the volumetric hair interaction); "
                  "state restored"};
    }
  }
  {
    StageTimer t(prof, Stage::kBodyCollision);
    BodyCollisionStage(model, options, pool, ws, state, prof);
  }
  // Before the bonds and the clock move, so that a diverged step leaves
  // nothing of itself behind.
  if (const int n = FirstDivergedNode(*state); n >= 0) {
    RestoreStart(model, *ws, pose_start, state);
    return {StatusCode::kInternal, "step: simulation diverged (non-finite node " +
                                       std::to_string(n) + "); state restored"};
  }
  {
    StageTimer t(prof, Stage::kBonds);
    prof->bonds_broken = UpdateBonds(model, h, state);
    prof->bonds = static_cast<int>(state->bonds.size());
  }
  state->time += h;
  ++state->steps;
  prof->total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return Status::Ok();
}

}  // namespace hairsim
