// Water and fixative on the hair: application to regions, drying, washing
// out, and the bonds fixative forms (docs/MODEL.md 3 and 5).
#pragma once

#include "hairsim/sim/region.h"
#include "hairsim/sim/status.h"
#include "hairsim/sim/step.h"

namespace hairsim {

struct HairModel;
struct HairState;

struct ApplyResult {
  int nodes_touched = 0;  // nodes with non-zero weight in the region
  int bonds_formed = 0;
};

// An amount or a product strength: in [0, 1]; the message names `field`.
Status ValidateAmount(double amount, const std::string& field);

// Adds `amount` in [0, 1] of water, weighted by the region, to every node.
Status ApplyWater(const HairModel& model, const Region& region, double amount, HairState* state,
                  ApplyResult* result);

// Adds fixative of product `strength` in [0, 1]; then bonds every pair of
// touching sections that both carry fixative (k_bond from amount and
// strength, rest length the current distance), finding them with the
// workspace's grid and threads. kResourceExhausted, with nothing applied,
// when more than max_pairs sections touch.
Status ApplyFixative(const HairModel& model, const Region& region, double amount, double strength,
                     HairState* state, StepWorkspace* workspace, ApplyResult* result,
                     size_t max_pairs = kMaxSectionPairs);

// Per-second wetness loss of a node at position p (evaporation set by
// humidity and temperature, plus the blow dryer's jet).
double DryingRate(const HairModel& model, const HairState& state, const Vec3& p);

// Advances drying and the washing-out of fixative by dt.
void UpdateSubstances(const HairModel& model, double dt, HairState* state);

// Weakens bonds in water and removes those stretched past their breaking
// force. Returns the number removed.
int UpdateBonds(const HairModel& model, double dt, HairState* state);

}  // namespace hairsim
