// The body mesh the renderer draws (scene_builder.h). No GL. Label: unit.
#include <gtest/gtest.h>

#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/body.h"

namespace hairsim {
namespace {

// The body pass culls back faces, so every body triangle must wind
// clockwise seen from outside (against its vertices' outward normals),
// whatever the head's pose.
TEST(BodyMeshTest, TrianglesWindClockwiseSeenFromOutside) {
  HeadPose pose;
  pose.position = Vec3(0.01, -0.02, 0.03);
  pose.rotation = Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, 1.0, -0.2).normalized()));
  for (const HeadPose& p : {HeadPose{}, pose}) {
    const BodyMesh m = MakeBodyMesh(DefaultBodyDef(), p);
    ASSERT_GT(m.index.size(), 0u);
    int wrong = 0, degenerate = 0;
    auto at = [&](const std::vector<float>& v, uint32_t i) {
      return Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    };
    for (size_t t = 0; t + 2 < m.index.size(); t += 3) {
      const uint32_t a = m.index[t], b = m.index[t + 1], c = m.index[t + 2];
      const Vec3 face =
          (at(m.position, b) - at(m.position, a)).cross(at(m.position, c) - at(m.position, a));
      if (face.norm() < 1e-12) {
        ++degenerate;  // the poles' collapsed triangles
        continue;
      }
      const Vec3 n = at(m.normal, a) + at(m.normal, b) + at(m.normal, c);
      wrong += face.dot(n) > 0.0;
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_LT(degenerate, static_cast<int>(m.index.size() / 3 / 5));
  }
}

}  // namespace
}  // namespace hairsim
