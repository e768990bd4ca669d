// Brush ray picking (brush.h): the first hair within the brush's radius of
// the ray, or the scalp through a gap, or nothing; on a turned head too.
// Label: unit.
#include "hairsim/sim/brush.h"

#include <gtest/gtest.h>

#include "hairsim/sim/state.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

// (q / r)^2 summed for world point p in the posed head's frame: 1 on the scalp.
double OnHead(const HairModel& m, const HairState& s, const Vec3& p) {
  const Vec3 q = s.head_pose.rotation.conjugate() * (p - s.head_pose.position) - m.body.head_center;
  return q.cwiseQuotient(m.body.head_radii).squaredNorm();
}

TEST(BrushTest, ARayThroughTheHairHitsTheFirstHairOnIt) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  const HairState s = MakeRestState(m);
  const Vec3 target = s.local[m.Node(3, m.nnode / 2)];
  const Vec3 origin = target + Vec3(0, 0, 2.0);
  const BrushHit hit = CastBrush(m, s, origin, Vec3(0, 0, -1), 0.01);
  ASSERT_EQ(hit.what, BrushHit::What::kHair) << BrushHitName(hit.what);
  EXPECT_LE(hit.distance, 2.0 + 1e-9);  // this hair, or one in front of it
  // The hit lies on a hair within reach of the ray.
  const Vec3 on_ray = origin + hit.distance * Vec3(0, 0, -1);
  EXPECT_LT((hit.point - on_ray).norm(), 0.01 + 0.02);
}

TEST(BrushTest, ARayPastEverythingMisses) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  const HairState s = MakeRestState(m);
  EXPECT_EQ(CastBrush(m, s, Vec3(1, 1, 1), Vec3(1, 1, 1), 0.02).what, BrushHit::What::kNone);
  EXPECT_EQ(CastBrush(m, s, Vec3(0, 0, 1), Vec3(0, 0, -1), 0.0).what, BrushHit::What::kNone);
}

TEST(BrushTest, ThroughAGapTheScalpIsHit) {
  GroomDef g = test::SmallCurly(1);  // one wisp: the face is bare
  const HairModel m = test::MakeModel(g);
  const HairState s = MakeRestState(m);
  const BrushHit hit = CastBrush(m, s, Vec3(0, -0.02, 1.0), Vec3(0, 0, -1), 0.005);
  ASSERT_EQ(hit.what, BrushHit::What::kScalp) << BrushHitName(hit.what);
  EXPECT_NEAR(OnHead(m, s, hit.point), 1.0, 1e-9);
  EXPECT_GT(hit.point.z(), 0.05);  // the front of the head, facing +z
}

// The shoulders stop the ray: a spray there does not wet the hair behind.
// Aimed 5 cm off the middle, between the neck and the hair that falls over
// the front of the shoulders (from 9-12 cm out).
TEST(BrushTest, TheBodyStopsTheRay) {
  const HairModel m = test::MakePresetModel("figure5");
  const HairState s = MakeRestState(m);
  const Vec3 shoulder = 0.5 * (m.body.shoulders.a + m.body.shoulders.b) + Vec3(0.05, 0, 0);
  const BrushHit hit = CastBrush(m, s, shoulder + Vec3(0, 0, 1), Vec3(0, 0, -1), 0.01);
  ASSERT_EQ(hit.what, BrushHit::What::kBody) << BrushHitName(hit.what);
  EXPECT_NEAR(hit.distance, 1.0 - m.body.shoulders.radius, 1e-6);
}

TEST(BrushTest, TheScalpFollowsATurnedHead) {
  const HairModel m = test::MakeModel(test::SmallCurly(1));
  HairState s = MakeRestState(m);
  s.head_pose.position = Vec3(0.05, 0, 0);
  s.head_pose.rotation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  const BrushHit hit = CastBrush(m, s, Vec3(0.05, -0.02, 1.0), Vec3(0, 0, -1), 0.005);
  ASSERT_EQ(hit.what, BrushHit::What::kScalp) << BrushHitName(hit.what);
  EXPECT_NEAR(OnHead(m, s, hit.point), 1.0, 1e-9);
  // Turned a quarter, the head shows its side (x radius) to +z.
  EXPECT_NEAR(hit.distance, 1.0 - m.body.head_radii.x() * std::sqrt(1 - 0.04), 2e-3);
}

// A tool aimed along a ray sits its standoff before the hair it points at,
// or, on a miss, before the ray's point nearest the head; never behind the
// ray's origin.
TEST(BrushTest, AnAimedToolStandsOffWhatItPointsAt) {
  const HairModel m = test::MakeModel(test::SmallCurly());
  const HairState s = MakeRestState(m);
  const Vec3 target = s.local[m.Node(3, m.nnode / 2)];
  const Vec3 origin = target + Vec3(0, 0, 2.0), down(0, 0, -1);
  const BrushHit hit = CastBrush(m, s, origin, down, 0.02);
  ASSERT_EQ(hit.what, BrushHit::What::kHair);
  // On the ray, 0.25 m short of where it met the hair.
  EXPECT_LT((AimPoint(m, s, origin, down, 0.25) - (origin + (hit.distance - 0.25) * down)).norm(),
            1e-9);
  // Past the head: before the point of the ray nearest the head's centre.
  const Vec3 above(0, 1.0, 2.0);
  EXPECT_LT((AimPoint(m, s, above, down, 0.25) - Vec3(0, 1.0, 0.25)).norm(), 1e-9);
  // A standoff longer than the way there: the ray's origin.
  EXPECT_EQ(AimPoint(m, s, origin, down, 5.0), origin);
}

}  // namespace
}  // namespace hairsim
