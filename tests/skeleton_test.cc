#include "sim/src/skeleton.h"

#include <gtest/gtest.h>

#include "hairsim/sim/state.h"
#include "sim/src/rng.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

double MaxLocalLengthError(const HairModel& m, const HairState& s) {
  double worst = 0;
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 1; i < m.nnode; ++i) {
      const int n = m.Node(w, i);
      const double len = (s.local[n] - s.local[n - 1]).norm();
      worst = std::max(worst, std::abs(len - m.local_length[n]) / m.local_length[n]);
    }
  return worst;
}

TEST(Skeleton, OffsetIsSqrtOfLocalSquaredMinusGlobalSquared) {
  EXPECT_DOUBLE_EQ(LocalOffset(0.05, 0.03), 0.04);
  EXPECT_DOUBLE_EQ(LocalOffset(0.05, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(LocalOffset(0.05, 0.07), 0.0);  // clamped: never imaginary
}

// TransportFrame normalises u by one Newton step, not a square root: a
// long chain of random turns (a far longer wisp than any groom's), each
// transport keeping the tangent where it was sent, stays orthonormal.
TEST(Skeleton, TransportedFramesStayOrthonormalAlongALongChain) {
  Rng rng(4);
  Frame f;
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    const Vec3 t =
        (f.t + 0.5 * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1))).normalized();
    f = TransportFrame(f, t);
    ASSERT_EQ(f.t, t);
    worst = std::max({worst, std::abs(f.u.norm() - 1), std::abs(f.v.norm() - 1),
                      std::abs(f.t.dot(f.u)), std::abs(f.t.dot(f.v)), std::abs(f.u.dot(f.v))});
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(Skeleton, LocalLengthsAreExactAtRestAndUnderAnyGlobalMotion) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  EXPECT_LT(MaxLocalLengthError(m, s), 1e-12);
  // Shake the global skeleton at random, then keep global <= local lengths.
  Rng rng(8);
  for (int n = 0; n < m.NodeCount(); ++n)
    if (n % m.nnode != 0)
      s.x[n] += 0.02 * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
  for (int w = 0; w < m.nwisp; ++w) LimitGlobalLengths(m, w, s.x.data());
  UpdateDerived(m, &s);
  EXPECT_LT(MaxLocalLengthError(m, s), 1e-12);
}

TEST(Skeleton, LocalNodeLiesPerpendicularToItsGlobalSegmentAtDistanceD) {
  const HairModel m = test::MakePresetModel("curly-medium");
  const HairState s = MakeRestState(m);
  for (int i = 1; i < m.nnode; ++i) {
    const int n = m.Node(3, i);
    const Vec3 seg = s.x[n] - s.x[n - 1];
    const Vec3 offset = (s.local[n] - s.local[n - 1]) - seg;
    EXPECT_NEAR(offset.dot(seg.normalized()), 0.0, 1e-12);
    EXPECT_NEAR(offset.norm(), LocalOffset(m.local_length[n], seg.norm()), 1e-12);
  }
}

TEST(Skeleton, CurlsStraightenWhenTheGlobalSkeletonIsStretched) {
  const HairModel m = test::MakePresetModel("curly-medium");
  HairState s = MakeRestState(m);
  // Pull wisp 0 straight down to full length: every global segment = dl.
  const int base = m.Node(0, 0);
  for (int i = 1; i < m.nnode; ++i)
    s.x[base + i] = s.x[base + i - 1] + Vec3(0, -m.local_length[base + i], 0);
  UpdateDerived(m, &s);
  for (int i = 0; i < m.nnode; ++i)
    // sqrt(dl^2 - dg^2) of equal lengths leaves ~1e-9 m of rounding per segment.
    EXPECT_LT((s.local[base + i] - s.x[base + i]).norm(), 1e-7) << "node " << i;
}

TEST(Skeleton, GlobalSegmentsNeverExceedLocalLengths) {
  const HairModel m = test::MakePresetModel("wavy-short");
  HairState s = MakeRestState(m);
  for (int n = 0; n < m.NodeCount(); ++n) s.x[n] *= 1.5;  // stretch everything
  int shortened = 0;
  for (int w = 0; w < m.nwisp; ++w) shortened += LimitGlobalLengths(m, w, s.x.data());
  EXPECT_GT(shortened, 0);
  for (int w = 0; w < m.nwisp; ++w)
    for (int i = 1; i < m.nnode; ++i) {
      const int n = m.Node(w, i);
      EXPECT_LE((s.x[n] - s.x[n - 1]).norm(), m.local_length[n] * (1 + 1e-12));
    }
}

TEST(Skeleton, FramesAreOrthonormalAndFollowTheSegments) {
  const HairModel m = test::MakePresetModel("curly-long");
  const HairState s = MakeRestState(m);
  for (int i = 1; i < m.nnode; ++i) {
    const int n = m.Node(7, i);
    const Frame& f = s.frame[n];
    EXPECT_NEAR(f.t.dot((s.x[n] - s.x[n - 1]).normalized()), 1.0, 1e-12);
    EXPECT_NEAR(f.t.dot(f.u), 0.0, 1e-12);
    EXPECT_NEAR(f.u.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.v.dot(f.t.cross(f.u)), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace hairsim
