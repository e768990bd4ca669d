// CameraRay (scene.h) is the inverse of the renderer's view and projection
// (camera_math.h): a point along the ray through (x, y) is drawn at (x, y).
// No GL. Label: unit.
#include <gtest/gtest.h>

#include "hairsim/renderer/scene.h"
#include "renderer/src/camera_math.h"

namespace hairsim {
namespace {

TEST(CameraTest, ARayThroughAPointOfThePictureIsDrawnAtThatPoint) {
  for (NamedView view : {NamedView::kFront, NamedView::kThreeQuarter, NamedView::kLeft}) {
    const Camera cam = NamedCamera(view, Vec3(0, -0.1, 0), 1.2);
    const double aspect = 640.0 / 480.0;
    const Mat4f vp = Perspective(cam.fov_y, aspect, cam.near_plane, cam.far_plane) *
                     LookAt(cam.eye, cam.target, cam.up);
    for (const auto& [x, y] : {std::pair{0.5, 0.5}, {0.1, 0.2}, {0.9, 0.75}}) {
      Vec3 o, d;
      CameraRay(cam, aspect, x, y, &o, &d);
      EXPECT_NEAR(d.norm(), 1.0, 1e-12);
      const Eigen::Vector4f c = vp * (o + 0.8 * d).cast<float>().homogeneous();
      EXPECT_NEAR(c.x() / c.w() * 0.5 + 0.5, x, 1e-5) << NamedViewName(view);
      EXPECT_NEAR(0.5 - c.y() / c.w() * 0.5, y, 1e-5) << NamedViewName(view);  // rows run down
    }
  }
}

}  // namespace
}  // namespace hairsim
