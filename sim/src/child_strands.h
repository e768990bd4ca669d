// Seeding of a model's drawn strands: each strand's wander (StrandWander),
// and the interpolated children (ChildStrand), both once per model.
#pragma once

#include <cstdint>
#include <vector>

#include "hairsim/sim/model.h"

namespace hairsim {

// A strand's wander (StrandWander) from its own seed: `strand` numbers the
// model's strands, children after the wisps' strands.
StrandWander SeedStrandWander(uint64_t seed, size_t strand, int nnode);

// m.nchild children for every wisp of m (roots, strands' colours and the
// groom set), deterministic in m.groom.seed: each blends its own wisp with
// two of the wisp's six nearest roots (those within three times the
// nearest's distance), at root weights (s, t) 2/3 uniform in the triangle,
// so the own wisp keeps at least a third.
std::vector<ChildStrand> SeedChildStrands(const HairModel& m);

}  // namespace hairsim
