#include "sim/src/forces.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "sim/src/rng.h"

namespace hairsim {
namespace {

// Central differences of the energy (-> force) and of the force (-> Jacobian).
template <typename Fn>
void CheckAgainstFiniteDifferences(Fn eval, const Vec3& d0, bool exact_jacobian) {
  const double eps = 1e-7;
  const SegmentForce f0 = eval(d0);
  Vec3 fd_force;
  Mat3 fd_jac;
  for (int k = 0; k < 3; ++k) {
    Vec3 dp = d0, dm = d0;
    dp[k] += eps;
    dm[k] -= eps;
    const SegmentForce fp = eval(dp), fm = eval(dm);
    fd_force[k] = -(fp.energy - fm.energy) / (2 * eps);
    fd_jac.col(k) = (fp.force - fm.force) / (2 * eps);
  }
  const double fscale = std::max(1e-9, f0.force.norm());
  EXPECT_LT((f0.force - fd_force).norm() / fscale, 1e-5)
      << "force vs -dE/dd at d=" << d0.transpose();
  if (exact_jacobian) {
    const double jscale = std::max(1e-9, f0.jacobian.norm());
    EXPECT_LT((f0.jacobian - fd_jac).norm() / jscale, 1e-5) << "jacobian vs finite differences\n"
                                                            << f0.jacobian << "\nvs\n"
                                                            << fd_jac;
  }
}

TEST(StretchSpring, ForceAndJacobianMatchFiniteDifferences) {
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 d(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05));
    const double rest = rng.Uniform(0.01, 0.06), k = rng.Uniform(0.1, 10.0);
    CheckAgainstFiniteDifferences([&](const Vec3& x) { return StretchSpring(x, rest, k, false); },
                                  d, true);
  }
}

TEST(StretchSpring, FollowsHookeAlongTheSegment) {
  // F = -k (|d| - rest) d/|d|: stretched by 1 cm with k = 2 N/m pulls back 0.02 N.
  const SegmentForce f = StretchSpring(Vec3(0, 0.05, 0), 0.04, 2.0, false);
  EXPECT_NEAR(f.force.y(), -0.02, 1e-12);
  EXPECT_NEAR(f.force.x(), 0.0, 1e-15);
  EXPECT_NEAR(f.energy, 0.5 * 2.0 * 0.01 * 0.01, 1e-15);
}

TEST(StretchSpring, DefiniteJacobianIsNegativeSemidefiniteWhenCompressed) {
  const SegmentForce f = StretchSpring(Vec3(0.01, 0.02, 0), 0.05, 3.0, true);
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(f.jacobian);
  EXPECT_LE(eig.eigenvalues().maxCoeff(), 1e-12);
}

Frame RandomFrame(Rng& rng) {
  const Vec3 t = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)).normalized();
  return MakeFrame(t, Vec3(rng.Uniform(-1, 1), 1.0, rng.Uniform(-1, 1)));
}

TEST(BendSpring, ForceAndJacobianMatchFiniteDifferences) {
  Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Frame ref = RandomFrame(rng);
    // Bends of up to about 60 degrees from the rest direction.
    const Vec3 d =
        0.04 * ref.t + rng.Uniform(-0.03, 0.03) * ref.u + rng.Uniform(-0.03, 0.03) * ref.v;
    const double k = rng.Uniform(1e-4, 1e-2);
    CheckAgainstFiniteDifferences([&](const Vec3& x) { return BendSpring(x, ref, k, false); }, d,
                                  true);
  }
}

TEST(BendSpring, TorquesAreMinusKTimesTheAngles) {
  Frame ref;  // t = y, u = x, v = z
  const double theta = 0.3, k = 0.01, len = 0.04;
  const Vec3 d = len * (std::cos(theta) * ref.t + std::sin(theta) * ref.u);
  const Eigen::Vector2d angles = BendAngles(d, ref);
  EXPECT_NEAR(angles.x(), theta, 1e-12);
  EXPECT_NEAR(angles.y(), 0.0, 1e-12);
  const SegmentForce f = BendSpring(d, ref, k, false);
  // Torque magnitude k theta at lever arm len: force k theta / len, pointing back to rest.
  EXPECT_NEAR(f.force.norm(), k * theta / len, 1e-9);
  EXPECT_LT(f.force.dot(ref.u), 0.0);
  EXPECT_NEAR(f.energy, 0.5 * k * theta * theta, 1e-15);
}

TEST(BendSpring, NoForceAtRestAndDefiniteJacobianIsNegativeSemidefinite) {
  Rng rng(9);
  const Frame ref = RandomFrame(rng);
  EXPECT_LT(BendSpring(0.03 * ref.t, ref, 0.01, false).force.norm(), 1e-15);
  const Vec3 d = 0.03 * ref.t + 0.02 * ref.u - 0.01 * ref.v;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(BendSpring(d, ref, 0.01, true).jacobian);
  EXPECT_LE(eig.eigenvalues().maxCoeff(), 1e-12);
}

TEST(BendReferenceFrame, TurnsTheParentOntoTheRestDirection) {
  Rng rng(2);
  const Frame parent = RandomFrame(rng);
  const Vec3 c = Vec3(0.8, 0.5, -0.2).normalized();
  const Frame ref = BendReferenceFrame(parent, RestBendFrame(c));
  EXPECT_NEAR(ref.t.dot(parent.t), c.x(), 1e-12);
  EXPECT_NEAR(ref.t.dot(parent.u), c.y(), 1e-12);
  EXPECT_NEAR(ref.u.dot(ref.t), 0.0, 1e-12);
  EXPECT_NEAR(ref.v.norm(), 1.0, 1e-12);
  // The same frame as transporting the parent onto the rest direction.
  const Frame direct =
      TransportFrame(parent, (c.x() * parent.t + c.y() * parent.u + c.z() * parent.v).normalized());
  EXPECT_LT((ref.t - direct.t).norm(), 1e-14);
  EXPECT_LT((ref.u - direct.u).norm(), 1e-14);
  EXPECT_LT((ref.v - direct.v).norm(), 1e-14);
}

}  // namespace
}  // namespace hairsim
