// The volumetric hair-hair interaction (hair_volume.h): the splat keeps
// the hair's mass, the friction blend keeps its momentum while damping
// neighbours' relative motion, dense hair is pushed apart. (That hair then
// passes through itself less: figure5_test.) Label: unit.
#include "sim/src/hair_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hairsim/sim/substances.h"
#include "sim/src/rng.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

constexpr double kH = 1.0 / 30.0;

// A settled small groom whose free nodes are given seeded random
// velocities: x = x_start + h v, as the solve leaves them.
struct Moving {
  HairModel m = test::MakeModel(test::SmallCurly(30));
  HairState s = MakeRestState(m);
  std::vector<Vec3> x_start;
  explicit Moving(double speed) {
    x_start = s.x;
    Rng rng(7);
    for (int n = 0; n < m.NodeCount(); ++n)
      if (n % m.nnode != 0)
        s.x[n] += kH * speed * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
  }
  Vec3 Momentum() const {
    Vec3 p = Vec3::Zero();
    for (int n = 0; n < m.NodeCount(); ++n)
      if (n % m.nnode != 0) p += s.mass[n] * (s.x[n] - x_start[n]) / kH;
    return p;
  }
  // Mass-weighted variance of the free nodes' velocities about their mean,
  // m^2/s^2.
  double Spread() const {
    const Vec3 mean = Momentum() / FreeMass();
    double sum = 0;
    for (int n = 0; n < m.NodeCount(); ++n)
      if (n % m.nnode != 0) sum += s.mass[n] * ((s.x[n] - x_start[n]) / kH - mean).squaredNorm();
    return sum / FreeMass();
  }
  double FreeMass() const {
    double sum = 0;
    for (int n = 0; n < m.NodeCount(); ++n)
      if (n % m.nnode != 0) sum += s.mass[n];
    return sum;
  }
};

TEST(HairVolume, TheSplatKeepsMassAndTheBlendKeepsMomentum) {
  for (double rate : {MaterialDef{}.volume_friction, 1e5}) {
    Moving h(0.5);
    const Vec3 before = h.Momentum();
    const double spread = h.Spread();
    h.m.material.volume_push = 0;  // the volume push is not a momentum exchange
    h.m.material.volume_friction = rate;
    VolumeGrid grid;
    const VolumeStats stats = ResolveHairVolume(h.m, kH, h.x_start, nullptr, &grid, &h.s);
    EXPECT_NEAR(stats.grid_mass, h.FreeMass(), 1e-12 * h.FreeMass());
    EXPECT_LT((h.Momentum() - before).norm(), 1e-9 * before.norm() + 1e-15) << rate;
    // Neighbours move more alike: the velocities' spread shrinks, by the
    // grid's averaging at the strongest friction (a cell here holds few
    // nodes, so that is ~12%).
    EXPECT_LT(h.Spread(), rate > 1e3 ? 0.95 * spread : spread) << rate;
  }
}

TEST(HairVolume, WetAndTreatedHairMoveMoreAsOne) {
  double spread[3];
  for (int k = 0; k < 3; ++k) {
    Moving h(0.5);
    if (k == 1) {
      ASSERT_TRUE(ApplyWater(h.m, Region::All(), 1.0, &h.s, nullptr).ok());
    }
    if (k == 2) {
      for (double& g : h.s.fixative) g = 1.0;
      UpdateSubstanceDerived(h.m, &h.s);
    }
    VolumeGrid grid;
    h.m.material.volume_push = 0;
    ResolveHairVolume(h.m, kH, h.x_start, nullptr, &grid, &h.s);
    spread[k] = h.Spread();
  }
  EXPECT_LT(spread[1], spread[0]);  // wet clumps more than dry
  EXPECT_LT(spread[2], spread[1]);  // fixative most of all
}

TEST(HairVolume, HairDenserThanAtRestIsPushedApart) {
  // Every free node squeezed halfway toward the groom's centre: denser
  // than at rest everywhere; the push moves nodes outward, none inward.
  HairModel m = test::MakeModel(test::SmallCurly(30));
  HairState s = MakeRestState(m);
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : s.x) centre += x;
  centre /= s.x.size();
  for (int n = 0; n < m.NodeCount(); ++n)
    if (n % m.nnode != 0) s.x[n] = centre + 0.5 * (s.x[n] - centre);
  const std::vector<Vec3> squeezed = s.x;
  VolumeGrid grid;
  m.material.volume_friction = m.material.volume_friction_wet = 0;
  m.material.volume_friction_fixative = 0;
  const VolumeStats stats = ResolveHairVolume(m, kH, squeezed, nullptr, &grid, &s);
  EXPECT_GT(stats.dense_cells, 0);
  double outward = 0;
  for (int n = 0; n < m.NodeCount(); ++n) {
    if (n % m.nnode == 0) continue;
    const Vec3 d = s.x[n] - squeezed[n];
    EXPECT_LE(d.norm(), 0.5 * grid.cell + 1e-12) << "node " << n;  // half a cell at most
    outward += d.dot((squeezed[n] - centre).normalized());
  }
  EXPECT_GT(outward, 0.0);
}

// Two parallel wisps, one driven head-on into the other at a tenth of a
// cell a step for twice the gap between them: without the grid it passes
// through by the whole gap; with it, it stops at the other. The grid
// resolves hair to its cell: closer than that the two move as one clump
// (the gradient is the same at both), but one never passes through the
// other by more than a quarter of a cell.
TEST(HairVolume, AWispDrivenIntoAnotherDoesNotPassThroughIt) {
  GroomDef g = MakeGroomDef(HairStyle::kStraight, HairLength::kLong, 1);
  g.wisp_count = 2;
  HairModel m = test::MakeModel(g);
  HairState s = MakeRestState(m);
  VolumeGrid grid;
  // Wisp 0 along x at z = 0, wisp 1 above it at z = gap; one grid's cell.
  ResolveHairVolume(m, kH, s.x, nullptr, &grid, &s);
  const double spacing = 0.02, gap = 2.0 * grid.cell, drive = 0.1 * grid.cell;
  for (int i = 0; i < m.nnode; ++i) {
    s.x[m.Node(0, i)] = Vec3(spacing * i, 0, 0);
    s.x[m.Node(1, i)] = Vec3(spacing * i, 0, gap);
  }
  auto mean_z = [&](int w) {
    double z = 0;
    for (int i = 1; i < m.nnode; ++i) z += s.x[m.Node(w, i)].z();
    return z / (m.nnode - 1);
  };
  const int steps = static_cast<int>(2.0 * gap / drive);
  auto drive_wisp = [&](bool interact) {
    HairState run = s;
    for (int k = 0; k < steps; ++k) {
      const std::vector<Vec3> start = run.x;
      for (int i = 1; i < m.nnode; ++i) run.x[m.Node(1, i)].z() -= drive;
      if (interact) ResolveHairVolume(m, kH, start, nullptr, &grid, &run);
    }
    std::swap(run, s);
    const double order = mean_z(1) - mean_z(0);
    std::swap(run, s);
    return order;
  };
  EXPECT_LT(drive_wisp(false), -0.5 * gap);  // passed through
  const double held = drive_wisp(true);
  EXPECT_GT(held, -0.25 * grid.cell)
      << "wisp 1 ended " << held << " m above wisp 0 (cell " << grid.cell << ")";
}

// A node gone non-finite (a diverging step, which Step then undoes) or one
// absurdly far off leaves the grid's size bounded and the splat defined
// (the fuzz build's UBSan once caught a NaN cast to a cell index).
TEST(HairVolume, NonFiniteAndFarNodesKeepTheGridBounded) {
  for (double bad : {std::nan(""), 1e300, -std::numeric_limits<double>::infinity()}) {
    Moving h(0.5);
    h.s.x[5] = Vec3(bad, 0.0, bad);
    VolumeGrid grid;
    ResolveHairVolume(h.m, kH, h.x_start, nullptr, &grid, &h.s);
    EXPECT_LE(std::max({grid.nx, grid.ny, grid.nz}), 50) << bad;
    EXPECT_GE(std::min({grid.nx, grid.ny, grid.nz}), 2) << bad;
  }
}

TEST(HairVolume, InteractionNamesRoundTrip) {
  for (HairInteraction i : {HairInteraction::kPairwise, HairInteraction::kVolumetric}) {
    HairInteraction back;
    ASSERT_TRUE(ParseHairInteraction(HairInteractionName(i), &back));
    EXPECT_EQ(back, i);
  }
  HairInteraction out;
  EXPECT_FALSE(ParseHairInteraction("hybrid", &out));
}

// Twice the strands in the same wisps: twice the mass in the same cells.
TEST(HairVolume, RestDensityFollowsTheHairsMass) {
  GroomDef g = test::SmallCurly(30);
  const HairModel light = test::MakeModel(g);
  g.strands_per_wisp *= 2;
  const HairModel heavy = test::MakeModel(g);
  EXPECT_GT(light.rest_density, 0.0);
  EXPECT_NEAR(heavy.rest_density, 2.0 * light.rest_density, 1e-9 * light.rest_density);
}

}  // namespace
}  // namespace hairsim
