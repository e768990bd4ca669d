#include "hairsim/sim/substances.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "collision.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "workspace.h"

namespace hairsim {

Status ValidateAmount(double amount, const std::string& field) {
  if (!std::isfinite(amount) || amount < 0.0 || amount > 1.0)
    return InvalidArgument(field + ": must be in [0, 1]");
  return Status::Ok();
}

namespace {

// Calls fn(node, weight) for every node with non-zero weight in the region.
// Nodes are tested at their local-skeleton position (where the hair is).
template <typename Fn>
int ForEachNodeIn(const HairModel& model, const HairState& state, const Region& region, Fn fn) {
  int touched = 0;
  std::vector<char> listed;
  if (region.kind == Region::Kind::kWisps) {
    listed.assign(model.nwisp, 0);
    for (int id : region.wisps) listed[id] = 1;
  }
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 0; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const double weight = region.kind == Region::Kind::kWisps
                                ? (listed[w] ? 1.0 : 0.0)
                                : RegionWeight(region, state.local[n], model.section[w]);
      if (weight <= 0.0) continue;
      ++touched;
      fn(n, weight);
    }
  return touched;
}

}  // namespace

Status ApplyWater(const HairModel& model, const Region& region, double amount, HairState* state,
                  ApplyResult* result) {
  if (Status s = ValidateAmount(amount, "amount"); !s.ok()) return s;
  if (Status s = ValidateRegion(region, model.nwisp); !s.ok()) return s;
  ApplyResult r;
  r.nodes_touched = ForEachNodeIn(model, *state, region, [&](int n, double weight) {
    state->wetness[n] = std::min(1.0, state->wetness[n] + amount * weight);
  });
  UpdateSubstanceDerived(model, state);
  if (result != nullptr) *result = r;
  return Status::Ok();
}

Status ApplyFixative(const HairModel& model, const Region& region, double amount, double strength,
                     HairState* state, StepWorkspace* workspace, ApplyResult* result,
                     size_t max_pairs) {
  if (Status s = ValidateAmount(amount, "amount"); !s.ok()) return s;
  if (Status s = ValidateAmount(strength, "strength"); !s.ok()) return s;
  if (Status s = ValidateRegion(region, model.nwisp); !s.ok()) return s;
  const MaterialDef& mat = model.material;
  // The touching pairs first: they follow the positions and the radii,
  // which fixative does not change, and a groom with too many is refused
  // before anything is applied.
  std::vector<SectionPair> pairs;
  if (!FindSectionPairs(model, *state, mat.bond_reach, &workspace->scratch()->grid,
                        workspace->pool(), &pairs, max_pairs))
    return {StatusCode::kResourceExhausted,
            "fixative: more than " + std::to_string(max_pairs) +
                " section pairs touch, too many to bond (too dense a groom)"};
  // Each touching pair forms at most one bond.
  if (state->bonds.size() + pairs.size() > kMaxBonds)
    return {StatusCode::kResourceExhausted,
            "fixative: the session holds " + std::to_string(state->bonds.size()) + " bonds, and " +
                std::to_string(pairs.size()) + " touching pairs could form more than the " +
                std::to_string(kMaxBonds) + " a session may hold"};
  ApplyResult r;
  std::vector<char> applied(model.NodeCount(), 0);
  r.nodes_touched = ForEachNodeIn(model, *state, region, [&](int n, double weight) {
    const double add = amount * weight;
    const double g = state->fixative[n];
    // Strength of the mixture on the node, weighted by amount.
    state->fix_strength[n] =
        (g * state->fix_strength[n] + add * strength) / std::max(g + add, 1e-12);
    state->fixative[n] = std::min(1.0, g + add);
    applied[n] = 1;
  });
  UpdateSubstanceDerived(model, state);

  // Dynamic bonds (paper 5.3): every touching pair of sections that carries
  // fixative, where this application reached at least one side, is joined
  // at its nearest global nodes.
  std::unordered_set<uint64_t> existing;
  for (const Bond& b : state->bonds)
    existing.insert((static_cast<uint64_t>(std::min(b.a, b.b)) << 32) | std::max(b.a, b.b));
  for (const SectionPair& sp : pairs) {
    // The section's global node nearest the contact (never the root).
    const int a = (sp.s < 0.5 && (sp.a - 1) % model.nnode != 0) ? sp.a - 1 : sp.a;
    const int b = (sp.t < 0.5 && (sp.b - 1) % model.nnode != 0) ? sp.b - 1 : sp.b;
    if (!applied[a] && !applied[b]) continue;
    const double ga = state->fixative[a], gb = state->fixative[b];
    if (ga < mat.bond_min_fixative || gb < mat.bond_min_fixative) continue;
    const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    if (!existing.insert(key).second) continue;
    Bond bond;
    bond.a = a;
    bond.b = b;
    bond.rest_length = (state->x[a] - state->x[b]).norm();
    const double s = 0.5 * (state->fix_strength[a] + state->fix_strength[b]);
    bond.stiffness = mat.bond_stiffness * std::sqrt(ga * gb) * s;
    if (bond.stiffness <= 0.0) continue;
    state->bonds.push_back(bond);
    ++r.bonds_formed;
  }
  if (result != nullptr) *result = r;
  return Status::Ok();
}

double DryingRate(const HairModel& model, const HairState& state, const Vec3& p) {
  const Environment& e = state.env;
  const MaterialDef& mat = model.material;
  // Evaporation: proportional to the air's dryness (1 at 50% humidity) and
  // doubling every 10 C.
  const double dryness = (1.0 - e.humidity) / 0.5;
  double rate = mat.evaporation_rate * dryness * std::exp2((e.temperature - 20.0) / 10.0);
  // Blow dryer: air flow dries a little; heat dries most (per 40 C above the air).
  const double jet = DryerWeight(e.dryer, p);
  if (jet > 0.0) {
    const double heat = std::max(0.0, e.dryer.temperature - e.temperature) / 40.0;
    rate += mat.dryer_drying_rate * jet * (0.25 + heat);
  }
  return rate;
}

void UpdateSubstances(const HairModel& model, double dt, HairState* state) {
  const MaterialDef& mat = model.material;
  for (int n = 0; n < model.NodeCount(); ++n) {
    double& f = state->wetness[n];
    // Water dissolves fixative (hairspray washes out).
    if (f > 0.0 && state->fixative[n] > 0.0) {
      state->fixative[n] *= std::exp(-mat.fixative_wash_rate * f * dt);
      if (state->fixative[n] < 1e-4) state->fixative[n] = 0.0;
    }
    if (f > 0.0) f = std::max(0.0, f - DryingRate(model, *state, state->local[n]) * dt);
  }
}

int UpdateBonds(const HairModel& model, double dt, HairState* state) {
  const MaterialDef& mat = model.material;
  const size_t before = state->bonds.size();
  auto gone = [&](Bond& b) {
    const double f = std::max(state->wetness[b.a], state->wetness[b.b]);
    if (f > 0.0) b.stiffness *= std::exp(-mat.bond_wash_rate * f * dt);
    const double stretch = std::abs((state->x[b.a] - state->x[b.b]).norm() - b.rest_length);
    // Breaking force tied to k_bond: |F| = k stretch > k * bond_break_stretch.
    return stretch > mat.bond_break_stretch || b.stiffness < 1e-3 * mat.bond_stiffness;
  };
  state->bonds.erase(std::remove_if(state->bonds.begin(), state->bonds.end(), gone),
                     state->bonds.end());
  return static_cast<int>(before - state->bonds.size());
}

}  // namespace hairsim
