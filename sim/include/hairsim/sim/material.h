// Material parameters of hair and of the substances on it. Every factor the
// solver uses is a named field here, never a literal in the solver;
// docs/MODEL.md 8 gives each one's source and valid range.
#pragma once

#include <algorithm>
#include <string>

#include "hairsim/sim/status.h"

namespace hairsim {

// How hair meets hair (docs/MODEL.md 4): the paper's contacts between
// touching sections of wisps, or a grid of the hair's density and velocity
// (friction and volume), whose cost does not grow with how densely hair packs.
enum class HairInteraction { kPairwise, kVolumetric };
const char* HairInteractionName(HairInteraction interaction);  // "pairwise", "volumetric"
// False for a name that is neither.
bool ParseHairInteraction(const std::string& name, HairInteraction* out);

struct MaterialDef {
  // --- Fibres ---
  double strand_radius = 40e-6;    // radius of one rendered strand, m
  double strand_density = 1300.0;  // keratin density, kg/m^3
  // Node mass is heavier near the root, where more strand length is carried
  // (decision): linear from root_mass_factor at the root to 1 at the tip.
  double root_mass_factor = 2.0;

  // --- Springs, per strand of the wisp (a wisp of n strands is n times stiffer;
  // air drag is per wisp) ---
  double bend_stiffness = 2.5e-5;   // k_theta = k_phi at the tip, N m / rad
  double root_bend_factor = 3.0;    // bending stiffness at the root / at the tip
  double stretch_stiffness = 0.06;  // k_len of a global segment, N / m
  double segment_damping = 2.0e-6;  // damping of relative node velocity, N s / m
  // Air drag per metre of global skeleton, per wisp, N s / m^2:
  // F = c L (v_air - v).
  double air_drag = 2.0e-3;

  // --- Water (paper 3.1, 5.1) ---
  double wet_mass_gain = 0.45;   // m = m_dry (1 + wet_mass_gain f)
  double wet_klen_factor = 3.0;  // k_len multiplier at f = 1 (longitudinal stiffness)
  // Bending multiplier at f = 1. Decision: the paper changes only k_len (by up to
  // 3x, above), but water plasticises keratin (its 3.1), and wet hair falls
  // flatter and hangs lower; halving bending stiffness gives that, where the
  // stiffer k_len alone would hold wet curls up.
  double wet_bend_factor = 0.5;
  // Wet adhesion (decision, docs/MODEL.md 3): the water film holds wet hair
  // to the scalp. A wet node whose global position lies h above its rest
  // on the head (its radius and 2.5 body_contact_margin above the skin),
  // 0 < h < wet_adhesion_reach, and above the ear line (body.h), is pulled
  // there by a spring of stiffness wet_adhesion f per metre of strand it
  // carries, damped by the film (wet_adhesion_damping f per metre of
  // strand), both in the implicit solve; and its local offset is pressed
  // flat along the scalp by f (1 - h / reach) (skeleton.h's ScalpPress):
  // wet hair lies on the scalp instead of standing off it at its combed
  // angle.
  double wet_adhesion = 2.0;          // N/m per m of strand at f = 1
  double wet_adhesion_damping = 0.1;  // N s/m per m of strand at f = 1
  double wet_adhesion_reach = 0.04;   // m

  // --- Fixative (paper 5.1, 5.3) ---
  double fixative_klen_factor = 10.0;  // k_len multiplier at amount 1, strength 1
  double fixative_bend_factor = 1.0;   // bending multiplier at amount 1, strength 1
  double fixative_mass_gain = 0.05;    // m += m_dry fixative_mass_gain g
  double bond_stiffness = 0.05;        // k_bond at amount 1, strength 1, N / m
  double bond_break_stretch = 0.02;    // a bond breaks above |F| > k_bond * this, m
  double bond_reach = 1.25;            // sections bond when closer than reach * (r_a + r_b)
  double bond_min_fixative = 0.05;     // both nodes need at least this much fixative
  // Water dissolves fixative: per second at full wetness, bonds lose this
  // fraction of k_bond (exponential) and the fixative amount decays alike.
  double bond_wash_rate = 0.5;      // 1 / s
  double fixative_wash_rate = 0.1;  // 1 / s

  // --- Collisions (paper 4.4) ---
  double body_friction = 0.3;  // fraction of tangential velocity removed on contact
  // Stiffness of the one-sided spring that holds a node out of the body
  // inside the implicit solve, per strand, N / m. It keeps the solve from
  // driving hair deep into the body that the push-out then has to undo.
  double body_contact_stiffness = 0.5;
  double body_contact_margin = 0.004;  // contacts enter the solve this far out, m
  // Damping of a node touching the body (friction with skin and cloth), per
  // strand, N s / m: a resting wisp comes to rest instead of chattering.
  double body_contact_damping = 2e-5;
  double hair_parallel_damping = 0.25;  // relative velocity removed for parallel sections
  double hair_separation = 0.5;         // fraction of hair-hair overlap resolved per step
  int body_iterations = 6;              // push-outs per segment in each sweep (of up to 8)

  // --- Hair-hair interaction (docs/MODEL.md 4, 4b) ---
  // hair_parallel_damping and hair_separation above are the pairwise model's.
  HairInteraction hair_interaction = HairInteraction::kPairwise;
  // Volumetric: rate of each node's blend toward the grid's velocity, 1/s,
  // for dry hair, and added at full wetness and at full fixative (wet hair
  // clumps, treated hair moves in bundles).
  double volume_friction = 3.0;
  double volume_friction_wet = 12.0;
  double volume_friction_fixative = 40.0;
  // Wet hair packs denser before it is pushed apart: the target density is
  // the rest density times (1 + gain x wetness).
  double volume_wet_density_gain = 1.5;
  // Displacement a step down the density's gradient, in cells, per unit of
  // relative excess density (at most half a cell a step).
  double volume_push = 0.25;

  // --- Drying (beyond the paper) ---
  // Wetness lost per second in still air at 20 C and 50% relative humidity.
  double evaporation_rate = 1.0 / 900.0;  // 1 / s (a full soak dries in 15 min)
  // Extra wetness lost per second at the centre of a blow dryer's jet, per
  // 40 C of jet temperature above the air.
  double dryer_drying_rate = 1.0 / 30.0;  // 1 / s
};

// Where the water film holds a wet node of `radius` (m) to the head: that
// high above the skin, outside the band where body contacts enter the
// solve (pulled onto the skin, soaked figure 5 left the body pass 712
// capsules a frame to push out, against 583 here and 74 dry; the rest is
// wet hair draped on the neck and shoulders), m.
inline double WetAdhesionRest(const MaterialDef& m, double radius) {
  return radius + 2.5 * m.body_contact_margin;
}
// The film's hold on a node h above that rest (m; <= 0 at or below it):
// 1 there, falling linearly to 0 at wet_adhesion_reach (per unit wetness;
// MaterialDef::wet_adhesion).
inline double WetAdhesionShare(const MaterialDef& m, double h) {
  return std::clamp(1.0 - h / m.wet_adhesion_reach, 0.0, 1.0);
}

inline MaterialDef DefaultMaterialDef() {
  return MaterialDef{};
}

// Every field finite and within a plausible range (material.cc), naming the
// first that is not.
Status ValidateMaterialDef(const MaterialDef& def);

}  // namespace hairsim
