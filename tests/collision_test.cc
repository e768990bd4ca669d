#include <gtest/gtest.h>

#include <set>

#include "hairsim/sim/collision.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

TEST(BodyCollision, NoCapsuleIsLeftInsideTheBodyWhileWindPushesHairAtTheHead) {
  const HairModel m = test::MakePresetModel("curly-long");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  double worst = 0;
  // Wind from the front and from the side in turn, blowing hair onto face and head.
  for (const Vec3& dir : {Vec3(0, -0.2, -1), Vec3(-1, 0, 0.3)}) {
    s.env.wind = test::GustyWind(9.0, dir);
    for (int k = 0; k < 45; ++k) {
      test::StepN(m, &s, 1, &ws);
      worst = std::max(worst, MaxBodyPenetration(m, s));
    }
  }
  // Within 0.1 mm (under 2% of the wisp radius) after every step: the
  // push-out runs a bounded number of sweeps, so a capsule can end a step grazing.
  EXPECT_LT(worst, 1e-4) << "worst " << worst;
}

TEST(BodyCollision, SphereContactDepthIsExact) {
  BodyDef body;
  body.head_radii = Vec3(0.1, 0.1, 0.1);
  double s;
  // A capsule whose axis lies 0.11 m from the centre, radius 0.02, penetrates 0.01 m.
  const BodyContact c =
      CapsuleBodyContact(body, HeadPose{}, Vec3(-0.05, 0.11, 0), Vec3(0.05, 0.11, 0), 0.02, &s);
  EXPECT_NEAR(c.depth, 0.01, 1e-12);
  EXPECT_NEAR(s, 0.5, 1e-12);
  EXPECT_NEAR(c.normal.y(), 1.0, 1e-12);
  // The posed head moves with its pose.
  HeadPose up;
  up.position = Vec3(0, 0.5, 0);
  EXPECT_LT(CapsuleBodyContact(body, up, Vec3(-0.05, 0.11, 0), Vec3(0.05, 0.11, 0), 0.02, &s).depth,
            0);
}

// Sum over touching section pairs of how far their capsules overlap, m.
double TotalOverlap(const HairModel& m, const HairState& s) {
  SectionGrid grid;
  std::vector<SectionPair> pairs;
  FindSectionPairs(m, s, 1.0, &grid, nullptr, &pairs);
  double sum = 0;
  for (const SectionPair& p : pairs)
    sum +=
        0.5 * (s.radius[p.a] + s.radius[p.a - 1] + s.radius[p.b] + s.radius[p.b - 1]) - p.distance;
  return sum;
}

TEST(HairCollision, ResponseSeparatesOverlappingWisps) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  SectionGrid grid;
  double last = TotalOverlap(m, s);
  ASSERT_GT(last, 0.0);
  const double first = last;
  for (int k = 0; k < 10; ++k) {
    std::vector<SectionPair> pairs;
    FindSectionPairs(m, s, 1.0, &grid, nullptr, &pairs);
    EXPECT_GT(ResolveHairContacts(m, pairs, 1.0 / 30, &s), 0);
    UpdateDerived(m, &s);
    const double now = TotalOverlap(m, s);
    EXPECT_LT(now, last) << "pass " << k;
    last = now;
  }
  EXPECT_LT(last, 0.8 * first);
}

TEST(HairCollision, PairsAreBetweenDifferentWispsAndIndependentOfThreads) {
  const HairModel m = test::MakePresetModel("figure5");
  const HairState s = MakeRestState(m);
  SectionGrid grid;
  StepWorkspace ws(2);
  std::vector<SectionPair> one, two;
  FindSectionPairs(m, s, 1.0, &grid, nullptr, &one);
  FindSectionPairs(m, s, 1.0, &grid, ws.pool(), &two);
  ASSERT_GT(one.size(), 100u);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].a, two[k].a);
    EXPECT_EQ(one[k].b, two[k].b);
    EXPECT_NE(one[k].a / m.nnode, one[k].b / m.nnode);
  }
  // Brute force over a sample of sections finds no pair the grid missed.
  int missed = 0;
  for (int a = 1; a < m.NodeCount(); a += 37) {
    if (a % m.nnode == 0) continue;
    for (int b = 1; b < m.NodeCount(); ++b) {
      if (b % m.nnode == 0 || a / m.nnode == b / m.nnode) continue;
      if (a % m.nnode <= kRootSectionsWithoutHairContact &&
          b % m.nnode <= kRootSectionsWithoutHairContact)
        continue;
      double sa, sb;
      ClosestSegmentParams(s.local[a - 1], s.local[a], s.local[b - 1], s.local[b], &sa, &sb);
      const Vec3 pa = s.local[a - 1] + sa * (s.local[a] - s.local[a - 1]);
      const Vec3 pb = s.local[b - 1] + sb * (s.local[b] - s.local[b - 1]);
      const double ra = 0.5 * (s.radius[a] + s.radius[a - 1]),
                   rb = 0.5 * (s.radius[b] + s.radius[b - 1]);
      if ((pa - pb).norm() >= ra + rb) continue;
      bool found = false;
      for (const SectionPair& p : one)
        if ((p.a == a && p.b == b) || (p.a == b && p.b == a)) found = true;
      missed += !found;
    }
  }
  EXPECT_EQ(missed, 0);
}

// The grid sorts its cells by counting while they fit a dense block; hair
// spread far apart takes the comparison sort instead. Both find the same
// pairs.
TEST(HairCollision, HairFarApartFindsTheSamePairs) {
  const HairModel m = test::MakePresetModel("figure5");
  const HairState s = MakeRestState(m);
  HairState far = s;
  const int moved = m.nwisp - 1;  // 5 km away: its cells break the dense block
  for (int i = 0; i < m.nnode; ++i) far.local[m.Node(moved, i)].x() += 5000.0;
  SectionGrid grid;
  std::vector<SectionPair> near_pairs, far_pairs;
  FindSectionPairs(m, s, 1.0, &grid, nullptr, &near_pairs);
  FindSectionPairs(m, far, 1.0, &grid, nullptr, &far_pairs);
  auto key = [&](const SectionPair& p) {
    return std::make_pair(std::min(p.a, p.b), std::max(p.a, p.b));
  };
  std::set<std::pair<int, int>> expected, found;
  for (const SectionPair& p : near_pairs)
    if (p.a / m.nnode != moved && p.b / m.nnode != moved) expected.insert(key(p));
  for (const SectionPair& p : far_pairs) found.insert(key(p));
  ASSERT_GT(expected.size(), 100u);
  EXPECT_EQ(found, expected);
  EXPECT_EQ(far_pairs.size(), found.size());  // each pair once
}

}  // namespace
}  // namespace hairsim
