#include "hairsim/sim/geometry.h"

#include <gtest/gtest.h>

#include "hairsim/sim/substances.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

TEST(StrandGeometry, EveryStrandFollowsItsLocalSkeletonInsideTheCrossSection) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  ASSERT_TRUE(ApplyWater(m, Region::Section(ScalpSection::kBack), 1.0, &s, nullptr).ok());
  StrandGeometry g;
  const int sub = 4;
  BuildStrandGeometry(m, s, sub, nullptr, &g);
  EXPECT_EQ(g.strand_count, m.nwisp * m.nstrand);
  EXPECT_EQ(g.verts_per_strand, (m.nnode - 1) * sub + 1);
  ASSERT_EQ(g.position.size(), static_cast<size_t>(g.strand_count) * g.verts_per_strand * 3);
  for (int w = 0; w < m.nwisp; w += 7)
    for (int k = 0; k < m.nstrand; ++k) {
      const size_t strand = static_cast<size_t>(w) * m.nstrand + k;
      for (int i = 0; i < m.nnode; ++i) {
        // Curve samples at the nodes interpolate the control points: within
        // the node's current radius of the local node.
        const size_t v = strand * g.verts_per_strand + static_cast<size_t>(i) * sub;
        const Vec3 p(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
        const int n = m.Node(w, i);
        EXPECT_LE((p - s.local[n]).norm(), s.radius[n] * (1 + 1e-5) + 1e-6);
        EXPECT_FLOAT_EQ(g.wetness[v], static_cast<float>(s.wetness[n]));
      }
      EXPECT_FLOAT_EQ(g.color[strand * 3], static_cast<float>(m.strand_color[strand].x()));
      EXPECT_FLOAT_EQ(g.radius[strand], static_cast<float>(m.material.strand_radius));
    }
}

TEST(StrandGeometry, WetStrandsGatherTowardsTheSkeleton) {
  const HairModel m = test::MakePresetModel("straight-medium");
  HairState dry = MakeRestState(m), wet = dry;
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  StrandGeometry gd, gw;
  BuildStrandGeometry(m, dry, 2, nullptr, &gd);
  BuildStrandGeometry(m, wet, 2, nullptr, &gw);
  auto spread = [&](const StrandGeometry& g, const HairState& s) {
    double sum = 0;
    for (int k = 0; k < m.nstrand; ++k) {
      const size_t v = static_cast<size_t>(k) * g.verts_per_strand + 10;
      const Vec3 p(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
      sum += (p - s.local[m.Node(0, 5)]).norm();
    }
    return sum / m.nstrand;
  };
  EXPECT_LT(spread(gw, wet), 0.2 * spread(gd, dry));
}

TEST(StrandGeometry, SameAnswerOnAnyThreadCount) {
  const HairModel m = test::MakePresetModel("wavy-medium");
  const HairState s = MakeRestState(m);
  StrandGeometry a, b;
  StepWorkspace ws(2);
  BuildStrandGeometry(m, s, 3, nullptr, &a);
  BuildStrandGeometry(m, s, 3, ws.pool(), &b);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.wetness, b.wetness);
  EXPECT_EQ(a.color, b.color);
}

}  // namespace
}  // namespace hairsim
