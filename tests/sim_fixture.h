// Shared helpers of the simulation tests: scenes defined once, tolerances.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"

namespace hairsim::test {

inline HairModel MakeModel(const GroomDef& g) {
  HairModel m;
  const Status s = BuildModel(g, MaterialDef{}, BodyDef{}, &m);
  EXPECT_TRUE(s.ok()) << s.message();
  return m;
}

inline HairModel MakePresetModel(const std::string& preset, uint64_t seed = 1) {
  GroomDef g;
  const Status s = GroomPreset(preset, seed, &g);
  EXPECT_TRUE(s.ok()) << s.message();
  return MakeModel(g);
}

// A small curly groom for tests that need dynamics but not figure 5's size.
inline GroomDef SmallCurly(int wisps = 40) {
  GroomDef g = MakeGroomDef(HairStyle::kCurly, HairLength::kMedium, 3);
  g.wisp_count = wisps;
  g.strands_per_wisp = 8;
  return g;
}

// Gusty wind from the side (+x), blowing hair across and against the head.
inline WindDef GustyWind(double speed, const Vec3& dir = Vec3(1.0, 0.0, 0.0)) {
  WindDef w;
  w.direction = dir;
  w.speed = speed;
  w.gust_amplitude = 0.6;
  w.gust_frequency = 0.7;
  w.turbulence = 0.3 * speed;
  w.seed = 11;
  return w;
}

inline void StepN(const HairModel& m, HairState* s, int n, StepWorkspace* ws,
                  const StepOptions& o = StepOptions{}) {
  for (int k = 0; k < n; ++k) {
    const Status st = Step(m, o, ws, s, nullptr);
    ASSERT_TRUE(st.ok()) << "step " << k << ": " << st.message();
  }
}

inline bool AllFinite(const HairState& s) {
  for (size_t n = 0; n < s.x.size(); ++n)
    if (!s.x[n].allFinite() || !s.v[n].allFinite() || !s.local[n].allFinite()) return false;
  return true;
}

}  // namespace hairsim::test
