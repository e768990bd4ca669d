// Dynamics of the global skeleton: stability, length preservation, roots
// following the head, and the basic response to gravity and wind.
#include <gtest/gtest.h>

#include <cmath>

#include "hairsim/sim/substances.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

double MaxLocalLengthError(const HairModel& m, const HairState& s) {
  double worst = 0;
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 1; i < m.nnode; ++i) {
      const int n = m.Node(w, i);
      worst = std::max(worst, std::abs((s.local[n] - s.local[n - 1]).norm() - m.local_length[n]) /
                                  m.local_length[n]);
    }
  return worst;
}

double MaxSpeed(const HairState& s) {
  double v = 0;
  for (const Vec3& x : s.v) v = std::max(v, x.norm());
  return v;
}

Vec3 MeanTip(const HairModel& m, const HairState& s) {
  Vec3 sum = Vec3::Zero();
  for (int w = 0; w < m.nwisp; ++w) sum += s.local[m.Node(w, m.nnode - 1)];
  return sum / m.nwisp;
}

TEST(Dynamics, LocalLengthsArePreservedThroughTenSecondsOfGustyWind) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  HairState s = MakeRestState(m);
  s.env.wind = test::GustyWind(6.0);
  StepWorkspace ws(1);
  for (int k = 0; k < 10; ++k) {
    test::StepN(m, &s, 30, &ws);
    EXPECT_LT(MaxLocalLengthError(m, s), 1e-6) << "after " << (k + 1) << " s";
  }
  EXPECT_GT(MaxSpeed(s), 0.05);  // the wind did move the hair
}

TEST(Dynamics, StableForSixtySecondsWithFixativeRaisingKlenTenfold) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  ASSERT_DOUBLE_EQ(m.material.fixative_klen_factor, 10.0);
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 1.0, &s, &ws, nullptr).ok());
  s.env.wind = test::GustyWind(8.0);
  for (int k = 0; k < 60; ++k) {
    test::StepN(m, &s, 30, &ws);
    ASSERT_TRUE(test::AllFinite(s)) << "at " << k << " s";
    ASSERT_LT(MaxSpeed(s), 15.0) << "at " << k << " s";
  }
}

TEST(Dynamics, HairSettlesAtRestWithoutWind) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  auto mean_speed = [&] {
    double sum = 0;
    for (const Vec3& v : s.v) sum += v.norm();
    return sum / m.NodeCount();
  };
  test::StepN(m, &s, 180, &ws);
  EXPECT_LT(mean_speed(), 0.01);  // mean node speed under 1 cm/s after 6 s
}

TEST(Dynamics, GravityPullsTipsDownAndWindBlowsThemDownwind) {
  const HairModel m = test::MakePresetModel("straight-long");
  StepWorkspace ws(1);
  HairState still = MakeRestState(m), weightless = still, windy = still;
  weightless.env.gravity = Vec3::Zero();
  windy.env.wind.speed = 5.0;
  windy.env.wind.direction = Vec3(1, 0, 0);
  test::StepN(m, &still, 30, &ws);
  test::StepN(m, &weightless, 30, &ws);
  test::StepN(m, &windy, 30, &ws);
  EXPECT_LT(MeanTip(m, still).y(), MeanTip(m, weightless).y() - 0.005);
  EXPECT_GT(MeanTip(m, windy).x(), MeanTip(m, still).x() + 0.02);
}

// Mean stretch of the global segments beyond their rest length, m.
double MeanStretch(const HairModel& m, const HairState& s) {
  double sum = 0;
  int n = 0;
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 1; i < m.nnode; ++i, ++n) {
      const int k = m.Node(w, i);
      sum += (s.x[k] - s.x[k - 1]).norm() - m.rest_global_length[k];
    }
  return sum / n;
}

TEST(Dynamics, WaterAndFixativeStiffenTheGlobalSegmentsAgainstTheirWeight) {
  // Hanging curls stretch their global segments under their own weight; k_len
  // x3 (water, with 1.45x the mass) and x10 (fixative) stretch them less.
  const HairModel m = test::MakeModel(test::SmallCurly());
  StepWorkspace ws(1);
  HairState dry = MakeRestState(m), wet = dry, fixed = dry;
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 1.0, &fixed, &ws, nullptr).ok());
  fixed.bonds.clear();  // k_len alone
  StepOptions o;
  o.hair_collisions = false;
  test::StepN(m, &dry, 90, &ws, o);
  test::StepN(m, &wet, 90, &ws, o);
  test::StepN(m, &fixed, 90, &ws, o);
  const double sd = MeanStretch(m, dry), sw = MeanStretch(m, wet), sf = MeanStretch(m, fixed);
  EXPECT_GT(sd, 1e-4);
  EXPECT_LT(sw, 0.8 * sd);
  EXPECT_LT(sf, 0.3 * sd);
}

TEST(Dynamics, RootsFollowTheHeadPose) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  HeadPose turned;
  turned.rotation = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitY()));
  turned.position = Vec3(0.0, 0.02, 0.01);
  s.head_target = turned;
  test::StepN(m, &s, 1, &ws);
  for (int w = 0; w < m.nwisp; ++w)
    EXPECT_LT((s.x[m.Node(w, 0)] - turned.Apply(m.root_position[w])).norm(), 1e-12);
  // The tips lag behind and then swing after the head.
  const Vec3 tip0 = MeanTip(m, s);
  test::StepN(m, &s, 30, &ws);
  EXPECT_GT((MeanTip(m, s) - tip0).norm(), 0.005);
  for (int w = 0; w < m.nwisp; ++w)
    EXPECT_LT((s.x[m.Node(w, 0)] - turned.Apply(m.root_position[w])).norm(), 1e-12);
}

TEST(Dynamics, InvalidTimeStepIsRejectedWithoutTouchingTheState) {
  const HairModel m = test::MakeModel(test::SmallCurly(5));
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  const uint64_t before = StateHash(s);
  StepOptions o;
  o.dt = -1;
  const Status st = Step(m, o, &ws, &s, nullptr);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("dt"), std::string::npos);
  EXPECT_EQ(StateHash(s), before);
}

// A groom too dense for the pair limit fails its step with every part of
// the state as it was (the failure comes after the solve and the drying).
TEST(Dynamics, AStepWithTooManyTouchingPairsFailsAndRestoresTheState) {
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 0.5, &s, nullptr).ok());
  s.env.wind = test::GustyWind(6.0);
  s.head_target.position = Vec3(0.01, 0, 0);
  StepWorkspace ws(2);
  const uint64_t before = StateHash(s);
  const std::vector<double> wetness = s.wetness;
  StepOptions o;
  o.max_hair_pairs = 100;
  const Status st = Step(m, o, &ws, &s, nullptr);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("hair_collision"), std::string::npos) << st.message();
  EXPECT_EQ(StateHash(s), before);
  EXPECT_EQ(s.wetness, wetness);
  EXPECT_EQ(s.steps, 0u);
  EXPECT_TRUE(Step(m, StepOptions{}, &ws, &s, nullptr).ok());  // the default limit holds it
}

// A step that diverges (here: a NaN gravity, which the service refuses but the
// core takes) reports it and leaves the state bit for bit as it was: nodes,
// substances, bonds, clock.
TEST(Dynamics, ADivergedStepLeavesTheStateAsItWas) {
  const HairModel m = test::MakeModel(test::SmallCurly(40));
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ASSERT_TRUE(ApplyWater(m, Region::All(), 0.3, &s, nullptr).ok());
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 1.0, &s, &ws, nullptr).ok());
  ASSERT_FALSE(s.bonds.empty());
  test::StepN(m, &s, 3, &ws);
  s.env.gravity.y() = std::nan("");
  const uint64_t before = StateHash(s);
  const Status st = Step(m, StepOptions{}, &ws, &s, nullptr);
  EXPECT_EQ(st.code(), StatusCode::kInternal);
  EXPECT_NE(st.message().find("diverged"), std::string::npos) << st.message();
  EXPECT_EQ(StateHash(s), before);
  EXPECT_EQ(s.steps, 3u);
}

TEST(Dynamics, ProfileTimesEveryNamedStage) {
  const HairModel m = test::MakeModel(test::SmallCurly(20));
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  StepProfile p;
  ASSERT_TRUE(Step(m, StepOptions{}, &ws, &s, &p).ok());
  double sum = 0;
  for (int k = 0; k < kStageCount; ++k) {
    EXPECT_GE(p.stage_ms[k], 0.0) << StageName(static_cast<Stage>(k));
    sum += p.stage_ms[k];
  }
  EXPECT_GT(p.total_ms, 0.0);
  EXPECT_LE(sum, p.total_ms * 1.001 + 1e-3);
  EXPECT_STREQ(StageName(Stage::kSolve), "solve");
}

}  // namespace
}  // namespace hairsim
