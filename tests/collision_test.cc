#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "overlap.h"
#include "sim/src/collision.h"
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

// The neck and shoulder capsules are skipped when bounding spheres keep a
// capsule clear of them; near them the depth must still be the exact one.
TEST(BodyCollision, NeckAndShoulderDepthIsExactWheneverACapsuleTouches) {
  BodyDef body;
  body.head_center = Vec3(0, 50, 0);  // out of the way: only neck and shoulders count
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int touching = 0, clear = 0;
  for (int k = 0; k < 20000; ++k) {
    // Segments up to 6 cm long around the neck and shoulders, radius 0.5-10 mm.
    const Vec3 a(0.25 * u(rng), -0.16 + 0.14 * u(rng), 0.12 * u(rng));
    const Vec3 b = a + 0.03 * Vec3(u(rng), u(rng), u(rng));
    const double r = 0.00525 + 0.00475 * u(rng);
    double expected = -1e30;
    for (const Capsule* cap : {&body.neck, &body.shoulders}) {
      double s, t;
      ClosestSegmentParams(a, b, cap->a, cap->b, &s, &t);
      const double d = ((a + s * (b - a)) - (cap->a + t * (cap->b - cap->a))).norm();
      expected = std::max(expected, r + cap->radius - d);
    }
    double s;
    const double depth = CapsuleBodyContact(body, HeadPose{}, a, b, r, &s).depth;
    if (expected > 0.0) {
      ++touching;
      ASSERT_NEAR(depth, expected, 1e-12) << "capsule " << k;
    } else {
      ++clear;
      ASSERT_LE(depth, 0.0) << "capsule " << k;
    }
  }
  EXPECT_GT(touching, 2000);  // both cases well sampled
  EXPECT_GT(clear, 2000);
}

TEST(HairCollision, ResponseSeparatesOverlappingWisps) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  SectionGrid grid;
  HairContactScratch scratch;
  double last = test::TotalOverlap(m, s);
  ASSERT_GT(last, 0.0);
  const double first = last;
  for (int k = 0; k < 10; ++k) {
    std::vector<SectionPair> pairs;
    FindSectionPairs(m, s, 1.0, &grid, nullptr, &pairs);
    EXPECT_GT(ResolveHairContacts(m, pairs, 1.0 / 30, nullptr, &scratch, &s), 0);
    UpdateDerived(m, &s);
    const double now = test::TotalOverlap(m, s);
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
// Past max_pairs the pass stops and reports it, on any thread count; at
// exactly the count it does not.
TEST(HairCollision, MorePairsThanTheLimitFailTheSameOnAnyThreadCount) {
  const HairModel m = test::MakePresetModel("figure5");
  const HairState s = MakeRestState(m);
  SectionGrid grid;
  std::vector<SectionPair> all;
  ASSERT_TRUE(FindSectionPairs(m, s, 1.0, &grid, nullptr, &all));
  ASSERT_GT(all.size(), 1000u);
  for (int threads : {1, 2, 3}) {
    StepWorkspace ws(threads);
    std::vector<SectionPair> pairs;
    EXPECT_FALSE(FindSectionPairs(m, s, 1.0, &grid, ws.pool(), &pairs, all.size() - 1)) << threads;
    EXPECT_TRUE(pairs.empty());
    EXPECT_FALSE(FindSectionPairs(m, s, 1.0, &grid, ws.pool(), &pairs, 10)) << threads;
    ASSERT_TRUE(FindSectionPairs(m, s, 1.0, &grid, ws.pool(), &pairs, all.size())) << threads;
    EXPECT_EQ(pairs.size(), all.size());
  }
}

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

// The grid's single-precision reject is conservative and its exact test is
// ClosestSegmentParams bit for bit: two straight wisps, near parallel (down
// to 1e-7 rad) or crossing, their axes a hair under or over touching, give
// the pairs a brute-force double-precision search gives, with the same s, t
// and distance.
TEST(HairCollision, SinglePrecisionRejectMissesNoTouchingPair) {
  const HairModel m = test::MakeModel(test::SmallCurly(6));
  HairState s = MakeRestState(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  SectionGrid grid;
  std::vector<SectionPair> pairs;
  int touching = 0, near_miss = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // Others far apart, in a row 10 m away.
    for (int w = 2; w < m.nwisp; ++w)
      for (int i = 0; i < m.nnode; ++i) s.local[m.Node(w, i)] = Vec3(10.0 + 3.0 * w, 0.02 * i, 0.0);
    const Vec3 origin(0.1 + u01(rng), 1.5 + u01(rng), -0.3 + u01(rng));
    const Vec3 dir = Vec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5).normalized();
    const Vec3 side = dir.unitOrthogonal();
    const double angle = std::pow(10.0, -7.0 + 7.0 * u01(rng));  // 1e-7 to 1 rad
    const Vec3 dir_b = (std::cos(angle) * dir + std::sin(angle) * dir.cross(side)).normalized();
    const double len = 0.01 + 0.02 * u01(rng);
    const double ra = s.radius[m.Node(0, 1)], rb = s.radius[m.Node(1, 1)];
    const double gap =
        (ra + rb) * (1.0 + (u01(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, -9.0 + 6.0 * u01(rng)));
    const Vec3 start_b = origin + gap * side + len * (u01(rng) * 4.0 - 2.0) * dir;
    for (int i = 0; i < m.nnode; ++i) {
      s.local[m.Node(0, i)] = origin + i * len * dir;
      s.local[m.Node(1, i)] = start_b + i * len * dir_b;
    }
    FindSectionPairs(m, s, 1.0, &grid, nullptr, &pairs);
    std::map<std::pair<int, int>, SectionPair> found;
    for (const SectionPair& p : pairs) found[{std::min(p.a, p.b), std::max(p.a, p.b)}] = p;
    for (int i = 1; i < m.nnode; ++i)
      for (int j = 1; j < m.nnode; ++j) {
        const int a = m.Node(0, i), b = m.Node(1, j);
        if (i <= kRootSectionsWithoutHairContact && j <= kRootSectionsWithoutHairContact) continue;
        double sa, sb;
        ClosestSegmentParams(s.local[a - 1], s.local[a], s.local[b - 1], s.local[b], &sa, &sb);
        const double d = ((s.local[a - 1] + sa * (s.local[a] - s.local[a - 1])) -
                          (s.local[b - 1] + sb * (s.local[b] - s.local[b - 1])))
                             .norm();
        const double limit = 0.5 * (s.radius[a] + s.radius[a - 1] + s.radius[b] + s.radius[b - 1]);
        const auto it = found.find({a, b});
        if (d >= limit) {
          EXPECT_TRUE(it == found.end()) << "trial " << trial << " pair " << a << "-" << b;
          near_miss += d < 1.001 * limit;
          continue;
        }
        ++touching;
        ASSERT_TRUE(it != found.end()) << "trial " << trial << " angle " << angle << " missed " << a
                                       << "-" << b << " at " << d << " < " << limit;
        EXPECT_EQ(it->second.a, a);  // the lower entry first: wisp 0
        EXPECT_EQ(it->second.s, sa);
        EXPECT_EQ(it->second.t, sb);
        EXPECT_EQ(it->second.distance, d);
      }
    EXPECT_EQ(found.size(), static_cast<size_t>(std::count_if(
                                pairs.begin(), pairs.end(), [&](const SectionPair& p) {
                                  return p.a / m.nnode < 2 && p.b / m.nnode < 2;
                                })));
  }
  // The trials reach both sides of the threshold.
  EXPECT_GT(touching, 1000);
  EXPECT_GT(near_miss, 100);
}

}  // namespace
}  // namespace hairsim
