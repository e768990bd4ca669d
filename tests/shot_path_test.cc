// A batch job's camera and head paths (server/shot_path.h): keys held at
// their frames, blends between them, the ends held, the head from rest.
#include "shot_path.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hairsim {
namespace {

Camera Looking(const Vec3& eye, double fov) {
  Camera c;
  c.eye = eye;
  c.target = Vec3(0, 0.1, 0);
  c.fov_y = fov;
  return c;
}

TEST(ShotPath, CameraHoldsAtItsKeysAndGoesRoundTheTargetBetween) {
  const std::vector<CameraKeyframe> keys = {{2, Looking(Vec3(0, 0, 1), 0.5)},
                                            {6, Looking(Vec3(1, 0, 0), 0.9)}};
  EXPECT_TRUE(CameraAt(keys, 0).eye.isApprox(Vec3(0, 0, 1)));  // before the first: held
  EXPECT_TRUE(CameraAt(keys, 2).eye.isApprox(Vec3(0, 0, 1)));
  // Halfway round the target (0, 0.1, 0), at the keys' distance.
  const Camera mid = CameraAt(keys, 4);
  const Vec3 from_target = mid.eye - Vec3(0, 0.1, 0);
  const double r = std::sqrt(1.01);  // both keys' distance from the target
  EXPECT_NEAR(from_target.norm(), r, 1e-12);
  const Vec3 da = Vec3(0, -0.1, 1), db = Vec3(1, -0.1, 0);
  EXPECT_NEAR(std::acos(from_target.normalized().dot(da.normalized())),
              std::acos(from_target.normalized().dot(db.normalized())), 1e-9);
  EXPECT_NEAR(mid.fov_y, 0.7, 1e-12);
  EXPECT_TRUE(mid.target.isApprox(Vec3(0, 0.1, 0)));
  EXPECT_NEAR(mid.up.norm(), 1.0, 1e-12);
  EXPECT_TRUE(CameraAt(keys, 6).eye.isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(CameraAt(keys, 99).eye.isApprox(Vec3(1, 0, 0)));  // after the last: held
}

TEST(ShotPath, HeadStartsAtRestAndTurnsAlongTheShortArc) {
  HeadPose turned;
  turned.position = Vec3(0.02, 0, 0);
  turned.rotation = Quat(Eigen::AngleAxisd(1.0, Vec3::UnitY()));
  const std::vector<HeadKeyframe> keys = {{3, turned}};
  // Rest at frame -1 (the shot's start), the key at frame 3: halfway at 1.
  EXPECT_TRUE(HeadAt(keys, -1).position.isZero());
  const HeadPose half = HeadAt(keys, 1);
  EXPECT_TRUE(half.position.isApprox(Vec3(0.01, 0, 0)));
  EXPECT_NEAR(Eigen::AngleAxisd(half.rotation).angle(), 0.5, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(HeadAt(keys, 3).rotation).angle(), 1.0, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(HeadAt(keys, 50).rotation).angle(), 1.0, 1e-9);
  EXPECT_TRUE(HeadAt({}, 10).position.isZero());  // no path: at rest
}

}  // namespace
}  // namespace hairsim
