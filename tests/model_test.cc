#include "hairsim/sim/model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "hairsim/sim/state.h"
#include "sim/src/collision.h"
#include "sim/src/skeleton.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

TEST(Groom, Figure5PresetIsThePapersHair) {
  const HairModel m = test::MakePresetModel("figure5");
  EXPECT_EQ(m.nwisp, 484);
  EXPECT_EQ(m.nstrand, 20);
  EXPECT_EQ(m.nnode, 16);
  EXPECT_EQ(m.nwisp * m.nstrand, 9680);
  EXPECT_EQ(m.groom.style, HairStyle::kCurly);
  // Red: the red channel dominates.
  EXPECT_GT(m.groom.color.x(), 3.0 * m.groom.color.y());
}

TEST(Groom, UnknownPresetIsNotFound) {
  GroomDef g;
  const Status s = GroomPreset("mohawk", 1, &g);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("preset"), std::string::npos);
}

TEST(Groom, ValidationNamesTheField) {
  GroomDef g = DefaultGroomDef();
  g.nodes_per_skeleton = 2;
  Status s = ValidateGroomDef(g);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("groom.nodes_per_skeleton"), std::string::npos);
  g = DefaultGroomDef();
  g.length = std::nan("");
  EXPECT_NE(ValidateGroomDef(g).message().find("groom.length"), std::string::npos);
}

TEST(Groom, RootsSitOnTheScalpAtTheDryRadius) {
  const HairModel m = test::MakePresetModel("curly-medium");
  for (int w = 0; w < m.nwisp; ++w) {
    Vec3 n;
    const double d = HeadSignedDistance(m.body, HeadPose{}, m.root_position[w], &n);
    EXPECT_NEAR(d, m.groom.wisp_radius + 0.001, 1e-3) << "wisp " << w;
    // Nowhere on the face: roots in front are high on the forehead.
    const Vec3 q = (m.root_position[w] - m.body.head_center).cwiseQuotient(m.body.head_radii);
    if (q.z() > 0.3) {
      EXPECT_GT(q.y(), 0.4);
    }
  }
}

TEST(Groom, RootsAreSpreadEvenly) {
  const HairModel m = test::MakePresetModel("figure5");
  // Nearest-neighbour distance between roots varies little (no clumps, no holes).
  double lo = 1e9, hi = 0;
  for (int a = 0; a < m.nwisp; ++a) {
    double nearest = 1e9;
    for (int b = 0; b < m.nwisp; ++b)
      if (a != b) nearest = std::min(nearest, (m.root_position[a] - m.root_position[b]).norm());
    lo = std::min(lo, nearest);
    hi = std::max(hi, nearest);
  }
  EXPECT_GT(lo, 0.004);
  EXPECT_LT(hi / lo, 3.0);
}

TEST(Groom, EverySectionHasWisps) {
  const HairModel m = test::MakePresetModel("figure5");
  std::set<ScalpSection> seen(m.section.begin(), m.section.end());
  EXPECT_EQ(static_cast<int>(seen.size()), kScalpSectionCount);
}

TEST(Groom, SameSeedSameGroomOtherSeedOther) {
  const HairModel a = test::MakePresetModel("wavy-medium", 4);
  const HairModel b = test::MakePresetModel("wavy-medium", 4);
  const HairModel c = test::MakePresetModel("wavy-medium", 5);
  EXPECT_EQ(StateHash(MakeRestState(a)), StateHash(MakeRestState(b)));
  EXPECT_NE(StateHash(MakeRestState(a)), StateHash(MakeRestState(c)));
}

TEST(Groom, StraightHairHasCoincidentSkeletonsCurlyDoesNot) {
  const HairModel s = test::MakePresetModel("straight-medium");
  const HairModel c = test::MakePresetModel("curly-medium");
  const HairState ss = MakeRestState(s), cs = MakeRestState(c);
  double straight_offset = 0, curly_offset = 0;
  for (int n = 0; n < s.NodeCount(); ++n) straight_offset += (ss.local[n] - ss.x[n]).norm();
  for (int n = 0; n < c.NodeCount(); ++n) curly_offset += (cs.local[n] - cs.x[n]).norm();
  EXPECT_LT(straight_offset / s.NodeCount(), 1e-12);
  // Curly: the local skeleton circles the global one at about the curl radius.
  EXPECT_GT(curly_offset / c.NodeCount(), 0.3 * c.groom.curl_radius);
  EXPECT_LT(curly_offset / c.NodeCount(), 3.0 * c.groom.curl_radius);
}

TEST(Groom, MassIsHeavierAtTheRootAndMatchesTheStrands) {
  const HairModel m = test::MakePresetModel("straight-long");
  const MaterialDef& mat = m.material;
  double total = 0, length = 0;
  for (int i = 0; i < m.nnode; ++i) total += m.dry_mass[m.Node(0, i)];
  for (int i = 1; i < m.nnode; ++i) length += m.local_length[m.Node(0, i)];
  const double uniform =
      m.nstrand * mat.strand_density * kPi * mat.strand_radius * mat.strand_radius * length;
  // Linear taper from root_mass_factor to 1: total between 1x and factor x the uniform mass.
  EXPECT_GT(total, uniform);
  EXPECT_LT(total, mat.root_mass_factor * uniform);
  EXPECT_GT(m.dry_mass[m.Node(0, 1)], m.dry_mass[m.Node(0, m.nnode - 2)]);
}

TEST(Groom, NoRestCapsuleDeepInTheBody) {
  const HairModel m = test::MakePresetModel("figure5");
  const HairState s = MakeRestState(m);
  // The comb keeps the rest shape outside the body up to the curls' reach.
  EXPECT_LT(MaxBodyPenetration(m, s), m.groom.curl_radius * 2.0);
}

// At the crown the scalp is level: the comb must still lead the hair down
// the head. (Crown wisps once grew straight up, 15 cm above the head in
// figure 5; now the highest rest node of the long presets is ~4 cm up, the
// crown's layered volume.)
TEST(Groom, CrownHairLiesOnTheHead) {
  for (const char* preset : {"figure5", "straight-long", "curly-long", "wavy-medium"}) {
    const HairModel m = test::MakePresetModel(preset);
    const double top = m.body.head_center.y() + m.body.head_radii.y();
    double highest = -1.0;
    for (const Vec3& p : m.rest_position) highest = std::max(highest, p.y() - top);
    EXPECT_LT(highest, 0.06) << preset;
  }
}

// No wisp arches off the head: over the scalp (above the ears), the
// highest any wisp's rest skeleton stands off the head is within 1.6x the
// median wisp's. Crown wisps once ran on level past the back of the head,
// 18 cm off it in figure 5 against a median of 7 (2.5x); now 9 against 6.6
// (1.36x), 1.34-1.42x over these presets.
TEST(Groom, NoWispArchesOffTheHead) {
  for (const char* preset : {"figure5", "straight-long", "wavy-medium", "straight-short"}) {
    const HairModel m = test::MakePresetModel(preset);
    const PosedBody body(m.body, HeadPose{});
    const double ear_y = m.body.head_center.y() - kEarLine * m.body.head_radii.y();
    std::vector<double> off(m.nwisp, 0.0);  // per wisp, m
    for (int w = 0; w < m.nwisp; ++w)
      for (int i = 0; i < m.nnode && m.rest_position[m.Node(w, i)].y() > ear_y; ++i) {
        Vec3 n;
        off[w] = std::max(off[w], HeadSignedDistance(body, m.rest_position[m.Node(w, i)], &n));
      }
    std::sort(off.begin(), off.end());
    EXPECT_LT(off.back(), 1.6 * off[off.size() / 2]) << preset;
  }
}

}  // namespace
}  // namespace hairsim
