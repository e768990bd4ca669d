// Bounds on the material parameters. The defaults come from docs/MODEL.md; a
// snapshot carries its own, so they are checked like any other input: each
// must be finite and within a range wide enough for any plausible hair, and
// body_iterations bounds a loop of the body pass.
#include "hairsim/sim/material.h"

#include <cmath>
#include <cstdio>

namespace hairsim {

const char* HairInteractionName(HairInteraction interaction) {
  return interaction == HairInteraction::kVolumetric ? "volumetric" : "pairwise";
}

bool ParseHairInteraction(const std::string& name, HairInteraction* out) {
  for (HairInteraction i : {HairInteraction::kPairwise, HairInteraction::kVolumetric})
    if (name == HairInteractionName(i)) {
      *out = i;
      return true;
    }
  return false;
}

Status ValidateMaterialDef(const MaterialDef& m) {
  struct Range {
    const char* name;
    double value, lo, hi;
    bool lo_open;  // the lower bound itself is refused (a divisor or a scale)
  };
  const Range ranges[] = {
      {"strand_radius", m.strand_radius, 0, 1e-3, true},
      {"strand_density", m.strand_density, 0, 1e5, true},
      {"root_mass_factor", m.root_mass_factor, 0, 100, true},
      {"bend_stiffness", m.bend_stiffness, 0, 1, false},
      {"root_bend_factor", m.root_bend_factor, 0, 100, false},
      {"stretch_stiffness", m.stretch_stiffness, 0, 1e3, true},
      {"segment_damping", m.segment_damping, 0, 1, false},
      {"air_drag", m.air_drag, 0, 1, false},
      {"wet_mass_gain", m.wet_mass_gain, 0, 10, false},
      {"wet_klen_factor", m.wet_klen_factor, 0, 100, true},
      {"wet_bend_factor", m.wet_bend_factor, 0, 100, false},
      {"wet_adhesion", m.wet_adhesion, 0, 100, false},
      {"wet_adhesion_damping", m.wet_adhesion_damping, 0, 10, false},
      {"wet_adhesion_reach", m.wet_adhesion_reach, 0, 0.2, true},
      {"fixative_klen_factor", m.fixative_klen_factor, 0, 1000, true},
      {"fixative_bend_factor", m.fixative_bend_factor, 0, 1000, false},
      {"fixative_mass_gain", m.fixative_mass_gain, 0, 10, false},
      {"bond_stiffness", m.bond_stiffness, 0, 100, false},
      {"bond_break_stretch", m.bond_break_stretch, 0, 1, true},
      {"bond_reach", m.bond_reach, 0, 4, true},
      {"bond_min_fixative", m.bond_min_fixative, 0, 1, false},
      {"bond_wash_rate", m.bond_wash_rate, 0, 100, false},
      {"fixative_wash_rate", m.fixative_wash_rate, 0, 100, false},
      {"body_friction", m.body_friction, 0, 1, false},
      {"body_contact_stiffness", m.body_contact_stiffness, 0, 1e3, false},
      {"body_contact_margin", m.body_contact_margin, 0, 0.05, false},
      {"body_contact_damping", m.body_contact_damping, 0, 1, false},
      {"hair_parallel_damping", m.hair_parallel_damping, 0, 1, false},
      {"hair_separation", m.hair_separation, 0, 1, false},
      {"body_iterations", static_cast<double>(m.body_iterations), 0, 64, false},
      {"evaporation_rate", m.evaporation_rate, 0, 1, false},
      {"dryer_drying_rate", m.dryer_drying_rate, 0, 10, false},
      {"volume_friction", m.volume_friction, 0, 1000, false},
      {"volume_friction_wet", m.volume_friction_wet, 0, 1000, false},
      {"volume_friction_fixative", m.volume_friction_fixative, 0, 1000, false},
      {"volume_wet_density_gain", m.volume_wet_density_gain, 0, 100, false},
      {"volume_push", m.volume_push, 0, 1, false},
  };
  if (m.hair_interaction != HairInteraction::kPairwise &&
      m.hair_interaction != HairInteraction::kVolumetric)
    return InvalidArgument("material.hair_interaction: must be pairwise or volumetric");
  for (const Range& r : ranges) {
    const bool above_lo = r.lo_open ? r.value > r.lo : r.value >= r.lo;
    if (std::isfinite(r.value) && above_lo && r.value <= r.hi) continue;
    char msg[160];
    std::snprintf(msg, sizeof msg, "material.%s: must be in %c%g, %g]", r.name,
                  r.lo_open ? '(' : '[', r.lo, r.hi);
    return InvalidArgument(msg);
  }
  return Status::Ok();
}

}  // namespace hairsim
