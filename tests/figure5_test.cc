// The paper's figure-5 effects, measured on the figure5 groom under each
// hair-hair interaction: wet hair is flatter and hangs lower; fixative
// keeps curls under wind and moves hair in bundles.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/substances.h"
#include "overlap.h"
#include "sim/src/skeleton.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

struct Shape {
  // Of the box holding the middle 90% of the local nodes along each axis,
  // m^3. The full bounding box is set by six nodes, one stray wisp's tip
  // among them; rounding-level changes to the step moved it by 3-4%.
  double bounding_volume = 0;
  double mean_radial = 0;  // mean distance of local nodes from the head's vertical axis, m
  double mean_tip_y = 0;   // m
};

Shape Measure(const HairModel& m, const HairState& s) {
  Shape out;
  out.bounding_volume = 1;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> c;
    for (const Vec3& p : s.local) c.push_back(p[axis]);
    std::sort(c.begin(), c.end());
    out.bounding_volume *= c[c.size() * 95 / 100] - c[c.size() * 5 / 100];
  }
  for (const Vec3& p : s.local)
    out.mean_radial += std::hypot(p.x() - m.body.head_center.x(), p.z() - m.body.head_center.z());
  out.mean_radial /= m.NodeCount();
  for (int w = 0; w < m.nwisp; ++w) out.mean_tip_y += s.local[m.Node(w, m.nnode - 1)].y();
  out.mean_tip_y /= m.nwisp;
  return out;
}

// Mean ratio of each curl's local offset to its rest offset (1: curls intact,
// 0: pulled straight).
double CurlRetention(const HairModel& m, const HairState& s) {
  double sum = 0;
  int count = 0;
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 2; i < m.nnode; ++i) {
      const int n = m.Node(w, i);
      const double rest = LocalOffset(m.local_length[n], m.rest_global_length[n]);
      if (rest < 1e-4) continue;
      sum += LocalOffset(m.local_length[n], (s.x[n] - s.x[n - 1]).norm()) / rest;
      ++count;
    }
  return sum / count;
}

// Figure 5's groom with the interaction under test.
class Figure5 : public testing::TestWithParam<HairInteraction> {
 protected:
  HairModel Model(MaterialDef material = MaterialDef{}) const {
    GroomDef g;
    EXPECT_TRUE(GroomPreset("figure5", 1, &g).ok());
    material.hair_interaction = GetParam();
    HairModel m;
    EXPECT_TRUE(BuildModel(g, material, BodyDef{}, &m).ok());
    return m;
  }
};

TEST_P(Figure5, WetHairTakesLessVolumeAndItsTipsHangLower) {
  const HairModel m = Model();
  HairState dry = MakeRestState(m), wet = dry;
  StepWorkspace ws(2);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  test::StepN(m, &dry, 60, &ws);
  test::StepN(m, &wet, 60, &ws);
  const Shape d = Measure(m, dry), w = Measure(m, wet);
  EXPECT_LT(w.bounding_volume, d.bounding_volume);
  EXPECT_LT(w.mean_radial, d.mean_radial);
  EXPECT_LT(w.mean_tip_y, d.mean_tip_y - 0.002);  // at least 2 mm lower
}

// Median height above the head of the nodes that lie above the ear line
// (global and local: the hair as simulated and as drawn), m.
struct ScalpHeights {
  double global = 0, local = 0;
};
ScalpHeights HeightsOverTheScalp(const HairModel& m, const HairState& s) {
  const PosedBody body(m.body, s.head_pose);
  std::vector<double> g, l;
  Vec3 n;
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 1; i < m.nnode; ++i) {
      const int k = m.Node(w, i);
      if (AboveEarLine(body, s.x[k])) g.push_back(HeadSignedDistance(body, s.x[k], &n));
      if (AboveEarLine(body, s.local[k])) l.push_back(HeadSignedDistance(body, s.local[k], &n));
    }
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {median(g), median(l)};
}

// Wet adhesion: soaked hair lies on the scalp (where dry hair stands off it
// at its combed angle, curls above it), and below the ear line it still
// hangs: its tips are as low as without adhesion or lower.
TEST_P(Figure5, WetHairLiesFlatOnTheScalpAndHangsBelowIt) {
  const HairModel m = Model();
  MaterialDef no_film;
  no_film.wet_adhesion = 0.0;
  const HairModel m_no_film = Model(no_film);
  HairState dry = MakeRestState(m), wet = dry, wet_no_film = dry;
  StepWorkspace ws(2);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  ASSERT_TRUE(ApplyWater(m_no_film, Region::All(), 1.0, &wet_no_film, nullptr).ok());
  test::StepN(m, &dry, 60, &ws);
  test::StepN(m, &wet, 60, &ws);
  test::StepN(m_no_film, &wet_no_film, 60, &ws);
  const ScalpHeights d = HeightsOverTheScalp(m, dry), w = HeightsOverTheScalp(m, wet);
  const ScalpHeights nf = HeightsOverTheScalp(m_no_film, wet_no_film);
  EXPECT_LT(w.global, 0.5 * d.global) << "dry " << d.global << " m, wet " << w.global;
  EXPECT_LT(w.local, 0.5 * d.local) << "dry " << d.local << " m, wet " << w.local;
  EXPECT_LT(w.local, 0.5 * nf.local) << "without the film " << nf.local << " m";
  EXPECT_LT(Measure(m, wet).mean_tip_y, Measure(m_no_film, wet_no_film).mean_tip_y + 0.005);
  for (const Vec3& v : wet.v) ASSERT_LT(v.norm(), 5.0);  // held, not flung
}

TEST_P(Figure5, FixativeKeepsCurlsUnderWindAndMovesHairInBundles) {
  const HairModel m = Model();
  StepWorkspace ws(2);
  HairState dry = MakeRestState(m), fixed = dry;
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 1.0, &fixed, &ws, nullptr).ok());
  const std::vector<Bond> formed = fixed.bonds;
  ASSERT_GT(formed.size(), 0u);
  dry.env.wind = fixed.env.wind = test::GustyWind(7.0, Vec3(1, 0, -0.3));
  test::StepN(m, &dry, 60, &ws);
  test::StepN(m, &fixed, 60, &ws);
  EXPECT_GT(CurlRetention(m, fixed), CurlRetention(m, dry) + 0.05);
  EXPECT_GT(fixed.bonds.size(), 0u);
  // Bonded nodes move together: their relative velocity is smaller than the
  // same node pairs' relative velocity in untreated hair.
  double rel_fixed = 0, rel_dry = 0;
  for (const Bond& b : formed) {
    rel_fixed += (fixed.v[b.a] - fixed.v[b.b]).norm();
    rel_dry += (dry.v[b.a] - dry.v[b.b]).norm();
  }
  EXPECT_LT(rel_fixed, 0.8 * rel_dry);
}

// Wet hair shrinks; drying gives its volume back. Evaporation here dries a
// soak in a second (15 minutes by default) and saturated air holds the
// water in until the test lets it dry.
TEST_P(Figure5, DryingGivesWetHairItsVolumeBack) {
  MaterialDef fast_drying;
  fast_drying.evaporation_rate = 1.0;  // 1 / s at 20 C and 50% humidity
  const HairModel m = Model(fast_drying);
  HairState dry = MakeRestState(m);
  dry.env.humidity = 1.0;
  HairState wet = dry;
  StepWorkspace ws(2);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  test::StepN(m, &dry, 60, &ws);
  test::StepN(m, &wet, 60, &ws);
  const Shape soaked = Measure(m, wet);
  ASSERT_LT(soaked.mean_radial, Measure(m, dry).mean_radial);
  dry.env.humidity = wet.env.humidity = 0.5;
  test::StepN(m, &dry, 120, &ws);
  test::StepN(m, &wet, 120, &ws);
  EXPECT_EQ(*std::max_element(wet.wetness.begin(), wet.wetness.end()), 0.0);
  const Shape d = Measure(m, dry), w = Measure(m, wet);
  // Most of what the water took comes back, and the dried hair ends within
  // 3% of hair that was never wet.
  EXPECT_GT(w.mean_radial - soaked.mean_radial, 0.5 * (d.mean_radial - soaked.mean_radial));
  EXPECT_NEAR(w.mean_radial, d.mean_radial, 0.03 * d.mean_radial);
  EXPECT_NEAR(w.bounding_volume, d.bounding_volume, 0.03 * d.bounding_volume);
}

// Wind from above presses the hair onto the head; once it stops, the hair
// springs back to within 3% of its spread before the push.
TEST_P(Figure5, HairPressedFlatByWindSpringsBackToItsSpread) {
  const HairModel m = Model();
  HairState s = MakeRestState(m);
  StepWorkspace ws(2);
  test::StepN(m, &s, 30, &ws);
  const Shape before = Measure(m, s);
  s.env.wind = test::GustyWind(8.0, Vec3(0, -1, 0));
  test::StepN(m, &s, 30, &ws);
  const Shape pressed = Measure(m, s);
  ASSERT_LT(pressed.mean_radial, 0.97 * before.mean_radial);
  s.env.wind = WindDef{};
  test::StepN(m, &s, 90, &ws);
  const Shape after = Measure(m, s);
  EXPECT_NEAR(after.mean_radial, before.mean_radial, 0.03 * before.mean_radial)
      << "pressed to " << pressed.mean_radial;
}

// Two seconds of gusty wind press figure 5's hair together. Without any
// hair-hair interaction it passes through itself; either model holds it
// apart, the volumetric grid at least as well as the paper's contacts.
TEST(Figure5Interactions, HairPassesThroughItselfLessUnderEitherModel) {
  GroomDef g;
  ASSERT_TRUE(GroomPreset("figure5", 1, &g).ok());
  auto growth = [&](bool collide, HairInteraction interaction) {
    MaterialDef material;
    material.hair_interaction = interaction;
    HairModel m;
    EXPECT_TRUE(BuildModel(g, material, BodyDef{}, &m).ok());
    HairState s = MakeRestState(m);
    s.env.wind = test::GustyWind(6.0);
    StepWorkspace ws(2);
    StepOptions o;
    o.hair_collisions = collide;
    const double at_rest = test::TotalOverlap(m, s);
    test::StepN(m, &s, 60, &ws, o);
    return test::TotalOverlap(m, s) - at_rest;
  };
  const double none = growth(false, HairInteraction::kPairwise);
  const double pairwise = growth(true, HairInteraction::kPairwise);
  const double volumetric = growth(true, HairInteraction::kVolumetric);
  EXPECT_GT(none, 0.0);
  EXPECT_LT(pairwise, 0.9 * none) << "none " << none << ", pairwise " << pairwise;
  EXPECT_LT(volumetric, pairwise) << "pairwise " << pairwise << ", volumetric " << volumetric;
}

INSTANTIATE_TEST_SUITE_P(Interactions, Figure5,
                         testing::Values(HairInteraction::kPairwise, HairInteraction::kVolumetric),
                         [](const testing::TestParamInfo<HairInteraction>& i) {
                           return std::string(HairInteractionName(i.param));
                         });

}  // namespace
}  // namespace hairsim
