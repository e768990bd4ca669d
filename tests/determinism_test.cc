// Same model, inputs and seed give bit-identical state on any thread count.
#include <gtest/gtest.h>

#include "hairsim/sim/substances.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

uint64_t RunScene(int threads, bool trim = false,
                  HairInteraction interaction = HairInteraction::kPairwise) {
  MaterialDef material;
  material.hair_interaction = interaction;
  HairModel m;
  EXPECT_TRUE(BuildModel(test::SmallCurly(60), material, BodyDef{}, &m).ok());
  HairState s = MakeRestState(m);
  StepWorkspace ws(threads);
  s.env.wind = test::GustyWind(5.0);
  EXPECT_TRUE(ApplyWater(m, Region::Section(ScalpSection::kBack), 0.8, &s, nullptr).ok());
  EXPECT_TRUE(
      ApplyFixative(m, Region::Section(ScalpSection::kCrown), 1.0, 0.7, &s, &ws, nullptr).ok());
  for (int k = 0; k < 40; ++k) {
    test::StepN(m, &s, 1, &ws);
    if (trim && k % 3 == 0) ws.Trim();
  }
  return StateHash(s);
}

// Update only when the physics is meant to change, and say so in the commit.
constexpr uint64_t kGoldenHash = 0xe05bd7b0b6eecb65ull;

TEST(Determinism, GoldenHashForOneAndTwoThreads) {
  const uint64_t one = RunScene(1), two = RunScene(2), three = RunScene(3);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
  EXPECT_EQ(one, kGoldenHash) << "state hash is 0x" << std::hex << one;
}

// The volumetric interaction's own golden hash: its splat runs in node
// order, so any thread count gives the same bits.
constexpr uint64_t kVolumetricGoldenHash = 0x76f91d8a9da0fb30ull;

TEST(Determinism, VolumetricGoldenHashForOneTwoAndThreeThreads) {
  const HairInteraction v = HairInteraction::kVolumetric;
  const uint64_t one = RunScene(1, false, v), two = RunScene(2, false, v),
                 three = RunScene(3, true, v);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
  EXPECT_NE(one, kGoldenHash);
  EXPECT_EQ(one, kVolumetricGoldenHash) << "state hash is 0x" << std::hex << one;
}

// The workspace holds scratch only: giving it back between steps changes
// nothing, and what it holds grows with the touching pairs.
TEST(Determinism, TrimmingTheWorkspaceChangesNoResult) {
  EXPECT_EQ(RunScene(2, true), kGoldenHash);
  const HairModel m = test::MakePresetModel("figure5");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  const size_t empty = ws.ScratchBytes();
  test::StepN(m, &s, 1, &ws);
  // ~70k touching pairs at ~110 bytes each at the least, beside the nodes.
  EXPECT_GT(ws.ScratchBytes(), empty + 70'000 * 40);
  ws.Trim();
  EXPECT_EQ(ws.ScratchBytes(), empty);
}

}  // namespace
}  // namespace hairsim
