// How far hair has passed through hair: the depth by which the capsules
// of touching sections of different wisps overlap, summed, m. Shared by
// the collision and figure-5 tests.
#pragma once

#include <vector>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "sim/src/collision.h"

namespace hairsim::test {

inline double TotalOverlap(const HairModel& m, const HairState& s) {
  SectionGrid grid;
  std::vector<SectionPair> pairs;
  FindSectionPairs(m, s, 1.0, &grid, nullptr, &pairs);
  double sum = 0;
  for (const SectionPair& p : pairs)
    sum +=
        0.5 * (s.radius[p.a] + s.radius[p.a - 1] + s.radius[p.b] + s.radius[p.b - 1]) - p.distance;
  return sum;
}

}  // namespace hairsim::test
