#include "hairsim/sim/state.h"

#include <gtest/gtest.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>

#include "hairsim/sim/snapshot.h"
#include "hairsim/sim/substances.h"
#include "largest_allocation.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

TEST(State, SerialisesAndRestoresBitForBit) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  s.env.wind = test::GustyWind(3.0);
  s.env.dryer.on = true;
  ASSERT_TRUE(ApplyWater(m, Region::Section(ScalpSection::kCrown), 0.7, &s, nullptr).ok());
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 0.9, 0.6, &s, &ws, nullptr).ok());
  test::StepN(m, &s, 10, &ws);
  const std::string bytes = SerializeState(s);
  HairState r;
  ASSERT_TRUE(DeserializeState(m, bytes, &r).ok());
  EXPECT_EQ(SerializeState(r), bytes);
  EXPECT_EQ(StateHash(r), StateHash(s));
  // Derived fields come back too.
  for (int n = 0; n < m.NodeCount(); ++n) {
    EXPECT_EQ(r.local[n], s.local[n]);
    EXPECT_EQ(r.radius[n], s.radius[n]);
  }
  // And the futures are identical.
  test::StepN(m, &s, 5, &ws);
  test::StepN(m, &r, 5, &ws);
  EXPECT_EQ(StateHash(r), StateHash(s));
  // A turned head comes back bit for bit too (its quaternion is read as
  // written, not renormalised).
  for (int k = 1; k <= 20; ++k) {
    s.head_target.rotation = Quat(Eigen::AngleAxisd(0.05 * k, Vec3(1, 2 + k, 3).normalized()));
    ASSERT_TRUE(DeserializeState(m, SerializeState(s), &r).ok());
    EXPECT_EQ(SerializeState(r), SerializeState(s)) << k;
  }
}

TEST(State, RejectsBytesThatAreNotAStateOfThisModel) {
  const HairModel m = test::MakeModel(test::SmallCurly(20));
  const HairModel other = test::MakeModel(test::SmallCurly(21));
  const std::string bytes = SerializeState(MakeRestState(m));
  HairState r;
  EXPECT_EQ(DeserializeState(m, "nonsense", &r).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(DeserializeState(m, bytes.substr(0, bytes.size() - 3), &r).ok());
  EXPECT_NE(DeserializeState(other, bytes, &r).message().find("nodes"), std::string::npos);
  EXPECT_FALSE(DeserializeState(m, bytes + "x", &r).ok());
}

// Every byte of a state has one reading: a dryer flag of 2 read as on
// would be written back as 1, and the snapshot would not round-trip (found
// by snapshot_fuzz; tests/fuzz/corpus keeps the input).
TEST(State, AFlagByteOtherThanZeroOrOneIsRefused) {
  const HairModel m = test::MakeModel(test::SmallCurly(10));
  HairState s = MakeRestState(m);
  const std::string off = SerializeState(s);
  s.env.dryer.on = true;
  std::string on = SerializeState(s);
  size_t at = 0;
  while (at < on.size() && on[at] == off[at]) ++at;
  ASSERT_LT(at, on.size());
  on[at] = 2;
  HairState r;
  const Status st = DeserializeState(m, on, &r);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("dryer.on"), std::string::npos) << st.message();
}

// A header's counts are checked against the bytes that remain before
// anything is sized by them: a state claiming 64 bonds a node (the most
// allowed) with no bond bytes used to reserve them all (~12 MB here for a
// 0.6 MB input; 2 GB for a crafted 92 MB snapshot).
TEST(State, ACraftedBondCountAllocatesNothingTheBytesDoNotHold) {
  const HairModel m = test::MakePresetModel("figure5");
  std::string bytes = SerializeState(MakeRestState(m));
  const uint32_t nb = 64u * static_cast<uint32_t>(m.NodeCount());
  std::memcpy(&bytes[bytes.size() - 4], &nb, 4);  // no bonds: the count is the last word
  HairState r;
  test::largest_allocation = 0;
  const Status s = DeserializeState(m, bytes, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("truncated bonds"), std::string::npos) << s.message();
  EXPECT_LT(test::largest_allocation.load(), 2 * bytes.size());
}

// The same for a snapshot's groom: one declaring 20,000 wisps of 64 nodes
// over the bytes of 40 wisps is refused before its model is built.
TEST(Snapshot, AGroomTheBytesCannotHoldIsRefusedBeforeBuilding) {
  const HairModel m = test::MakeModel(test::SmallCurly(40));
  std::string bytes = SerializeSnapshot(m, MakeRestState(m));
  GroomDef g;
  ASSERT_TRUE(ReadSnapshotGroom(bytes, &g).ok());
  EXPECT_EQ(g.wisp_count, 40);
  // Magic, version, style (int), length (double), then wisp_count,
  // strands_per_wisp and nodes_per_skeleton (ints).
  const int32_t wisps = 20000, nodes = 64;
  ASSERT_EQ(std::memcmp(&bytes[20], &g.wisp_count, 4), 0);
  std::memcpy(&bytes[20], &wisps, 4);
  std::memcpy(&bytes[28], &nodes, 4);
  HairModel out_model;
  HairState out_state;
  test::largest_allocation = 0;
  for (const Status& s :
       {ReadSnapshotGroom(bytes, &g), DeserializeSnapshot(bytes, &out_model, &out_state)}) {
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find("cannot hold 1280000 nodes"), std::string::npos) << s.message();
  }
  EXPECT_LT(test::largest_allocation.load(), 2 * bytes.size());
}

// A snapshot carries its own material, body and state, so they are checked
// like any other input: a body_iterations of INT_MAX let the body pass loop
// without bound on a contact it cannot clear, and values out of range made
// every step diverge.
TEST(Snapshot, RefusesMaterialBodyAndStateOutOfRangeNamingTheField) {
  const HairModel m = test::MakeModel(test::SmallCurly(10));
  const HairState rest = MakeRestState(m);
  HairModel out_model;
  HairState out_state;
  ASSERT_TRUE(DeserializeSnapshot(SerializeSnapshot(m, rest), &out_model, &out_state).ok());
  auto refused = [&](const HairModel& model, const HairState& state) {
    const Status s = DeserializeSnapshot(SerializeSnapshot(model, state), &out_model, &out_state);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    return s.message();
  };
  HairModel bad = m;
  bad.material.body_iterations = INT_MAX;
  EXPECT_NE(refused(bad, rest).find("material.body_iterations"), std::string::npos);
  bad = m;
  bad.material.stretch_stiffness = std::nan("");
  EXPECT_NE(refused(bad, rest).find("material.stretch_stiffness"), std::string::npos);
  bad = m;
  bad.body.head_radii.y() = 0;
  EXPECT_NE(refused(bad, rest).find("body.head_radii"), std::string::npos);
  HairState s = rest;
  s.wetness[3] = 5;
  EXPECT_NE(refused(m, s).find("node 3"), std::string::npos);
  s = rest;
  s.env.wind.turbulence_scale = 0;
  EXPECT_NE(refused(m, s).find("turbulence_scale"), std::string::npos);
  s = rest;
  s.head_target.rotation.coeffs() *= 3;
  EXPECT_NE(refused(m, s).find("head pose"), std::string::npos);
}

// The hair-hair interaction is the model's: a snapshot keeps it, an
// unknown one is refused by name, and a version-1 snapshot (before the
// choice existed) loads as the pairwise model it was.
TEST(Snapshot, KeepsTheHairInteractionAndLoadsVersionOneAsPairwise) {
  MaterialDef material;
  material.hair_interaction = HairInteraction::kVolumetric;
  material.volume_push = 0.125;
  HairModel m;
  ASSERT_TRUE(BuildModel(test::SmallCurly(10), material, BodyDef{}, &m).ok());
  const HairState rest = MakeRestState(m);
  HairModel out_model;
  HairState out_state;
  ASSERT_TRUE(DeserializeSnapshot(SerializeSnapshot(m, rest), &out_model, &out_state).ok());
  EXPECT_EQ(out_model.material.hair_interaction, HairInteraction::kVolumetric);
  EXPECT_EQ(out_model.material.volume_push, 0.125);
  EXPECT_EQ(out_model.rest_density, m.rest_density);

  HairModel bad = m;
  bad.material.hair_interaction = static_cast<HairInteraction>(7);
  const Status refused = DeserializeSnapshot(SerializeSnapshot(bad, rest), &out_model, &out_state);
  EXPECT_NE(refused.message().find("material.hair_interaction"), std::string::npos)
      << refused.message();

  // Version 4: the same bytes without version 5's children_per_wisp and
  // wet adhesion (an int and three doubles just before the imported-groom
  // flag and the head-mesh flag, which are the two bytes before the
  // state's size); such a session had neither. Version 3 also without version 4's head-mesh flag;
  // version 2 also without version 3's imported-groom flag; version 1 also without the interaction
  // (an int) and its five volume_* doubles before that.
  const std::string v5 = SerializeSnapshot(m, rest);
  ASSERT_GT(m.nchild, 0);
  const size_t v5_fields = 4 + 3 * 8;
  const size_t v5_at = v5.size() - SerializeState(rest).size() - 8 - 2 - v5_fields;
  std::string v4 = v5.substr(0, v5_at) + v5.substr(v5_at + v5_fields);
  const uint32_t four = 4;
  std::memcpy(&v4[4], &four, 4);
  ASSERT_TRUE(DeserializeSnapshot(v4, &out_model, &out_state).ok());
  EXPECT_EQ(out_model.nchild, 0);
  EXPECT_EQ(out_model.material.wet_adhesion, 0.0);
  EXPECT_EQ(StateHash(out_state), StateHash(rest));
  const size_t mesh_flag = v4.size() - SerializeState(rest).size() - 8 - 1;
  std::string v3 = v4.substr(0, mesh_flag) + v4.substr(mesh_flag + 1);
  const uint32_t three = 3;
  std::memcpy(&v3[4], &three, 4);
  ASSERT_TRUE(DeserializeSnapshot(v3, &out_model, &out_state).ok());
  EXPECT_EQ(StateHash(out_state), StateHash(rest));
  const size_t size_pos = v3.size() - SerializeState(rest).size() - 8;
  std::string v2 = v3.substr(0, size_pos - 1) + v3.substr(size_pos);
  const uint32_t two = 2;
  std::memcpy(&v2[4], &two, 4);
  ASSERT_TRUE(DeserializeSnapshot(v2, &out_model, &out_state).ok());
  EXPECT_EQ(out_model.material.hair_interaction, HairInteraction::kVolumetric);
  EXPECT_EQ(StateHash(out_state), StateHash(rest));
  std::string v1 = v3.substr(0, size_pos - 1 - 44) + v3.substr(size_pos);
  const uint32_t one = 1;
  std::memcpy(&v1[4], &one, 4);
  ASSERT_TRUE(DeserializeSnapshot(v1, &out_model, &out_state).ok());
  EXPECT_EQ(out_model.material.hair_interaction, HairInteraction::kPairwise);
  EXPECT_EQ(StateHash(out_state), StateHash(rest));
}

}  // namespace
}  // namespace hairsim
