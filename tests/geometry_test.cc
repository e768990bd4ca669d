#include "hairsim/sim/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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
  EXPECT_EQ(g.strand_count, m.nwisp * (m.nstrand + m.nchild));
  EXPECT_EQ(g.strands_per_wisp, m.nstrand + m.nchild);
  EXPECT_EQ(g.children_per_wisp, m.nchild);
  EXPECT_EQ(g.verts_per_strand, (m.nnode - 1) * sub + 1);
  ASSERT_EQ(g.position.size(), static_cast<size_t>(g.strand_count) * g.verts_per_strand * 3);
  for (int w = 0; w < m.nwisp; w += 7)
    for (int k = 0; k < m.nstrand; ++k) {
      const size_t strand = static_cast<size_t>(w) * g.strands_per_wisp + k;
      const size_t model_strand = static_cast<size_t>(w) * m.nstrand + k;
      for (int i = 0; i < m.nnode; ++i) {
        // Curve samples at the nodes interpolate the control points: within
        // the node's current radius of the local node, and what the strand
        // strays (its jitter on two axes, its frizz).
        const size_t v = strand * g.verts_per_strand + static_cast<size_t>(i) * sub;
        const Vec3 p(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
        const int n = m.Node(w, i);
        const double u = static_cast<double>(i) / (m.nnode - 1);
        const double reach = s.radius[n] * (1 + std::sqrt(2.0) * kStrandJitter) +
                             kStrandFrizz * u * u * (1 - s.wetness[n]);
        EXPECT_LE((p - s.local[n]).norm(), reach * (1 + 1e-5) + 1e-6);
        EXPECT_FLOAT_EQ(g.wetness[v], static_cast<float>(s.wetness[n]));
      }
      EXPECT_FLOAT_EQ(g.color[strand * 3], static_cast<float>(m.strand_color[model_strand].x()));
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

// Strands of a wisp do not run as parallel rails: the distance between two
// of them changes along the wisp by a good part of the wisp's width.
TEST(StrandGeometry, StrandsOfAWispWanderAcrossIt) {
  const HairModel m = test::MakePresetModel("straight-medium");
  const HairState s = MakeRestState(m);
  StrandGeometry g;
  BuildStrandGeometry(m, s, 1, nullptr, &g);
  auto at = [&](int strand, int i) {
    const size_t v = static_cast<size_t>(strand) * g.verts_per_strand + i;
    return Vec3(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
  };
  double changed = 0;
  int pairs = 0;
  for (int w = 0; w < m.nwisp; w += 5)
    for (int k = 1; k < m.nstrand; ++k, ++pairs) {
      const int a = w * g.strands_per_wisp, b = a + k;
      double lo = 1e9, hi = 0;
      for (int i = 1; i < m.nnode / 2; ++i) {  // the upper half: little frizz
        const double d = (at(a, i) - at(b, i)).norm();
        lo = std::min(lo, d), hi = std::max(hi, d);
      }
      changed += (hi - lo) / s.radius[m.Node(w, 1)];
    }
  EXPECT_GT(changed / pairs, 0.2) << "mean change of a strand pair's distance, in wisp radii";
}

// Fixative bonds draw wisps into bundles: each bonded pair of nodes is
// drawn closer together than the same state without its bonds draws them,
// and a treated wisp's strands closer to its skeleton.
TEST(StrandGeometry, BondedWispsAreDrawnAsBundles) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  ASSERT_TRUE(ApplyFixative(m, Region::All(), 1.0, 1.0, &s, &ws, nullptr).ok());
  ASSERT_GT(s.bonds.size(), 10u);
  HairState unbonded = s;
  unbonded.bonds.clear();
  const int sub = 2;
  StrandGeometry bundled, apart;
  BuildStrandGeometry(m, s, sub, nullptr, &bundled);
  BuildStrandGeometry(m, unbonded, sub, nullptr, &apart);
  // A wisp's drawn centre at node i: the mean of its strands there.
  auto centre = [&](const StrandGeometry& g, int node) {
    const int w = node / m.nnode, i = node % m.nnode;
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < m.nstrand; ++k) {
      const size_t v =
          (static_cast<size_t>(w) * g.strands_per_wisp + k) * g.verts_per_strand + i * sub;
      c += Vec3(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
    }
    return Vec3(c / m.nstrand);
  };
  double together = 0, separate = 0;
  for (const Bond& b : s.bonds) {
    together += (centre(bundled, b.a) - centre(bundled, b.b)).norm();
    separate += (centre(apart, b.a) - centre(apart, b.b)).norm();
  }
  EXPECT_LT(together, 0.8 * separate);
  // Strands about their skeleton (fixative moves no node): a treated
  // wisp's lie closer than an untreated one's.
  StrandGeometry untreated;
  BuildStrandGeometry(m, MakeRestState(m), sub, nullptr, &untreated);
  auto spread = [&](const StrandGeometry& g) {
    double sum = 0;
    for (int strand = 0; strand < g.strand_count; ++strand) {
      const size_t v = static_cast<size_t>(strand) * g.verts_per_strand + 4 * sub;
      const Vec3 p(g.position[v * 3], g.position[v * 3 + 1], g.position[v * 3 + 2]);
      sum += (p - s.local[m.Node(strand / g.strands_per_wisp, 4)]).norm();
    }
    return sum;
  };
  EXPECT_LT(spread(apart), 0.8 * spread(untreated));
}

// Interpolated children (model.h's ChildStrand): they grow from the scalp
// between wisps, so the gaps between the wisps' own roots close, and they
// join their own wisp along the strand, sooner when wet.
TEST(StrandGeometry, ChildrenFillTheScalpBetweenWispsAndClumpIntoTheirWisp) {
  const HairModel m = test::MakePresetModel("curly-medium");
  ASSERT_EQ(m.nchild, m.nstrand);
  HairState dry = MakeRestState(m), wet = dry;
  ASSERT_TRUE(ApplyWater(m, Region::All(), 1.0, &wet, nullptr).ok());
  StrandGeometry g, gw;
  BuildStrandGeometry(m, dry, 1, nullptr, &g);
  BuildStrandGeometry(m, wet, 1, nullptr, &gw);
  const int per = g.strands_per_wisp, vps = g.verts_per_strand;
  auto vertex = [&](const StrandGeometry& geo, int strand, int i) {
    const size_t v = static_cast<size_t>(strand) * vps + i;
    return Vec3(geo.position[v * 3], geo.position[v * 3 + 1], geo.position[v * 3 + 2]);
  };
  // Midway between each wisp's root and its children's neighbours' roots:
  // the nearest drawn root, of the wisps' own strands alone and of all.
  double own = 0, all = 0;
  int gaps = 0;
  for (int w = 0; w < m.nwisp; w += 3)
    for (int k = 0; k < m.nchild; k += 4) {
      const ChildStrand& c = m.child[static_cast<size_t>(w) * m.nchild + k];
      if (c.neighbour[0] == w) continue;
      const Vec3 mid = 0.5 * (m.root_position[w] + m.root_position[c.neighbour[0]]);
      double near_own = 1e9, near_all = 1e9;
      for (int s = 0; s < g.strand_count; ++s) {
        const double d = (vertex(g, s, 0) - mid).norm();
        near_all = std::min(near_all, d);
        if (s % per < m.nstrand) near_own = std::min(near_own, d);
      }
      own += near_own, all += near_all, ++gaps;
    }
  ASSERT_GT(gaps, 20);
  EXPECT_LT(all, 0.6 * own) << "mean distance to the nearest root, " << own / gaps << " m without";
  // Past kChildSpanDry (dry) and kChildSpanWet (wet) a child is one of its
  // wisp's strands: within the reach the wisp's own strands keep.
  for (int w = 0; w < m.nwisp; w += 5)
    for (int k = 0; k < m.nchild; ++k) {
      const int strand = w * per + m.nstrand + k;
      for (int i = 0; i < m.nnode; ++i) {
        const double u = static_cast<double>(i) / (m.nnode - 1);
        const int n = m.Node(w, i);
        const double reach =
            dry.radius[n] * (1 + std::sqrt(2.0) * kStrandJitter) + kStrandFrizz * u * u + 1e-6;
        if (u >= kChildSpanDry) {
          EXPECT_LE((vertex(g, strand, i) - dry.local[n]).norm(), reach);
        }
        const double wet_reach = wet.radius[n] * (1 + std::sqrt(2.0) * kStrandJitter) + 1e-6;
        if (u >= kChildSpanWet) {
          EXPECT_LE((vertex(gw, strand, i) - wet.local[n]).norm(), wet_reach);
        }
      }
    }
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
