#include "hairsim/sim/state.h"

#include <gtest/gtest.h>

#include "hairsim/sim/substances.h"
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
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 0.9, 0.6, &s, ws.grid(), nullptr, nullptr).ok());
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

}  // namespace
}  // namespace hairsim
