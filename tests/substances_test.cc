#include "hairsim/sim/substances.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "sim/src/collision.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

TEST(Water, RegionWetsOnlyNodesInsideIt) {
  const HairModel m = test::MakePresetModel("straight-medium");
  HairState s = MakeRestState(m);
  const Region r = Region::HalfSpace(Vec3(0, 0, 0), Vec3(1, 0, 0));  // the left half (+x)
  ApplyResult res;
  ASSERT_TRUE(ApplyWater(m, r, 0.8, &s, &res).ok());
  EXPECT_GT(res.nodes_touched, 0);
  for (int n = 0; n < m.NodeCount(); ++n) {
    if (s.local[n].x() >= 0) {
      EXPECT_DOUBLE_EQ(s.wetness[n], 0.8);
    } else {
      EXPECT_EQ(s.wetness[n], 0.0);
    }
  }
}

TEST(Water, FalloffGivesPartialWetness) {
  const HairModel m = test::MakePresetModel("straight-medium");
  HairState s = MakeRestState(m);
  const Vec3 c = s.local[m.Node(5, 8)];
  ASSERT_TRUE(ApplyWater(m, Region::Sphere(c, 0.02, 0.05), 1.0, &s, nullptr).ok());
  int partial = 0;
  for (int n = 0; n < m.NodeCount(); ++n) {
    const double d = (s.local[n] - c).norm();
    if (d <= 0.02) {
      EXPECT_DOUBLE_EQ(s.wetness[n], 1.0);
    } else if (d >= 0.07) {
      EXPECT_EQ(s.wetness[n], 0.0);
    } else {
      EXPECT_NEAR(s.wetness[n], 1.0 - (d - 0.02) / 0.05, 1e-12);
      ++partial;
    }
  }
  EXPECT_GT(partial, 0);
}

TEST(Water, SectionAndWispRegions) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  ASSERT_TRUE(ApplyWater(m, Region::Section(ScalpSection::kFringe), 1.0, &s, nullptr).ok());
  ASSERT_TRUE(ApplyWater(m, Region::Wisps({0, 17}), 0.5, &s, nullptr).ok());
  for (int w = 0; w < m.nwisp; ++w) {
    double expect = m.section[w] == ScalpSection::kFringe ? 1.0 : 0.0;
    if (w == 0 || w == 17) expect = std::min(1.0, expect + 0.5);
    EXPECT_DOUBLE_EQ(s.wetness[m.Node(w, 7)], expect) << "wisp " << w;
  }
}

TEST(Water, AddsMassShrinksRadiusAndAmountsAreValidated) {
  const HairModel m = test::MakePresetModel("curly-short");
  HairState s = MakeRestState(m);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 0.5, &s, nullptr).ok());
  const int n = m.Node(2, 5);
  EXPECT_DOUBLE_EQ(s.mass[n], m.dry_mass[n] * (1.0 + 0.45 * 0.5));
  const double wr = std::sqrt(static_cast<double>(m.nstrand)) * m.material.strand_radius;
  EXPECT_DOUBLE_EQ(m.wet_radius, wr);
  EXPECT_DOUBLE_EQ(s.radius[n], m.dry_radius[n] - (m.dry_radius[n] - wr) * 0.5);
  const Status bad = ApplyWater(m, Region::All(), 1.5, &s, nullptr);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("amount"), std::string::npos);
  EXPECT_FALSE(ApplyWater(m, Region::All(), NAN, &s, nullptr).ok());
}

TEST(Drying, BringsWetnessMassAndRadiusBackToDry) {
  const HairModel m = test::MakePresetModel("straight-short");
  HairState s = MakeRestState(m);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &s, nullptr).ok());
  s.env.temperature = 30.0;
  s.env.humidity = 0.3;
  const double rate = DryingRate(m, s, s.local[0]);
  EXPECT_GT(rate, m.material.evaporation_rate);  // warm dry air dries faster than the reference
  // Evaporate for longer than 1 / rate: every node is back to dry.
  const double t = 1.2 / rate;
  for (double done = 0; done < t; done += 1.0) UpdateSubstances(m, 1.0, &s);
  UpdateDerived(m, &s);
  for (int n = 0; n < m.NodeCount(); ++n) {
    EXPECT_EQ(s.wetness[n], 0.0);
    EXPECT_DOUBLE_EQ(s.mass[n], m.dry_mass[n]);
    EXPECT_DOUBLE_EQ(s.radius[n], m.dry_radius[n]);
  }
}

TEST(Drying, HumidAirSlowsItAndABlowDryerSpeedsItUpWhereItPoints) {
  const HairModel m = test::MakePresetModel("straight-short");
  HairState s = MakeRestState(m);
  const Vec3 p = s.local[m.Node(0, 3)];
  const double base = DryingRate(m, s, p);
  s.env.humidity = 0.9;
  EXPECT_LT(DryingRate(m, s, p), base);
  s.env.humidity = 0.5;
  s.env.dryer.on = true;
  s.env.dryer.origin = p + Vec3(0, 0, 0.3);
  s.env.dryer.direction = Vec3(0, 0, -1);
  EXPECT_GT(DryingRate(m, s, p), 10 * base);
  EXPECT_DOUBLE_EQ(DryingRate(m, s, p + Vec3(0.5, 0, 0)), base);  // outside the jet
}

TEST(Fixative, FormsBondsBetweenTouchingTreatedSections) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ApplyResult res;
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 0.8, &s, &ws, &res).ok());
  EXPECT_GT(res.bonds_formed, 100);
  EXPECT_EQ(static_cast<int>(s.bonds.size()), res.bonds_formed);
  for (const Bond& b : s.bonds) {
    EXPECT_NE(b.a / m.nnode, b.b / m.nnode);  // between different wisps
    EXPECT_DOUBLE_EQ(b.rest_length, (s.x[b.a] - s.x[b.b]).norm());
    EXPECT_NEAR(b.stiffness, m.material.bond_stiffness * 0.8, 1e-12);
  }
  // Applying again does not duplicate bonds.
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 0.2, 0.8, &s, &ws, &res).ok());
  EXPECT_EQ(res.bonds_formed, 0);
}

TEST(Fixative, MoreTouchingPairsThanTheLimitApplyNothing) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ApplyResult res;
  const Status st = ApplyFixative(m, Region::All(), 1.0, 0.8, &s, &ws, &res, 100);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("fixative"), std::string::npos) << st.message();
  EXPECT_TRUE(s.bonds.empty());
  EXPECT_EQ(*std::max_element(s.fixative.begin(), s.fixative.end()), 0.0);
  EXPECT_EQ(s.mass, MakeRestState(m).mass);
}

// A session holds at most kMaxBonds bonds (what bounds its snapshot's
// size): fixative that could form more is refused, with nothing applied.
TEST(Fixative, BondsStopAtTheSessionsLimit) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  s.bonds.assign(kMaxBonds - 10, Bond{0, m.nnode, 0.01, 0.01});
  StepWorkspace ws(1);
  ApplyResult res;
  const Status st = ApplyFixative(m, Region::All(), 1.0, 0.8, &s, &ws, &res);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("bonds"), std::string::npos) << st.message();
  EXPECT_EQ(s.bonds.size(), kMaxBonds - 10);
  EXPECT_EQ(*std::max_element(s.fixative.begin(), s.fixative.end()), 0.0);
}

TEST(Fixative, UntreatedHairGetsNoBondsAndStrengthIsValidated) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ApplyResult res;
  ASSERT_TRUE(
      ApplyFixative(m, Region::Section(ScalpSection::kCrown), 1.0, 1.0, &s, &ws, &res).ok());
  for (const Bond& b : s.bonds) {
    EXPECT_GE(s.fixative[b.a], m.material.bond_min_fixative);
    EXPECT_GE(s.fixative[b.b], m.material.bond_min_fixative);
  }
  const Status bad = ApplyFixative(m, Region::All(), 1.0, -0.1, &s, &ws, &res);
  EXPECT_NE(bad.message().find("strength"), std::string::npos);
}

TEST(Bonds, BreakAboveTheirForceThresholdAndDissolveInWater) {
  const HairModel m = test::MakePresetModel("straight-short");
  HairState s = MakeRestState(m);
  const int a = m.Node(0, 4), b = m.Node(1, 4);
  s.bonds.push_back({a, b, (s.x[a] - s.x[b]).norm(), 0.05});
  s.bonds.push_back(
      {m.Node(2, 4), m.Node(3, 4), (s.x[m.Node(2, 4)] - s.x[m.Node(3, 4)]).norm(), 0.05});
  // Stretch the first past k_bond * bond_break_stretch / k_bond.
  s.x[a] += (s.x[a] - s.x[b]).normalized() * (m.material.bond_break_stretch * 1.5);
  EXPECT_EQ(UpdateBonds(m, 1.0 / 30, &s), 1);
  ASSERT_EQ(s.bonds.size(), 1u);
  // Water washes the second out over time.
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &s, nullptr).ok());
  const double k0 = s.bonds[0].stiffness;
  UpdateBonds(m, 1.0, &s);
  ASSERT_EQ(s.bonds.size(), 1u);
  EXPECT_NEAR(s.bonds[0].stiffness, k0 * std::exp(-m.material.bond_wash_rate), 1e-12);
  for (int k = 0; k < 30; ++k) UpdateBonds(m, 1.0, &s);
  EXPECT_TRUE(s.bonds.empty());
}

}  // namespace
}  // namespace hairsim
