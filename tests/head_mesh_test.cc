// Mesh heads (head_mesh.h): the readers, the signed distance field against
// shapes known in closed form, and hair that rests on a head no ellipsoid
// fits without passing through it.
#include "hairsim/sim/head_mesh.h"

#include <gtest/gtest.h>

#include "hairsim/sim/snapshot.h"
#include "largest_allocation.h"
#include "mesh_fixture.h"
#include "sim/src/rng.h"
#include "sim_fixture.h"

namespace hairsim::test {
namespace {

HeadMesh Read(const std::string& bytes, MeshFormat f = MeshFormat::kObj, double scale = 1.0) {
  HeadMesh m;
  const Status s = ReadHeadMesh(f, bytes, FileFrame{scale, UpAxis::kY}, &m);
  EXPECT_TRUE(s.ok()) << s.message();
  return m;
}

// The rounded box's implicit function, > 0 outside (not a distance).
double RoundedBox(const Vec3& q, const Vec3& r) {
  return std::pow(std::abs(q.x() / r.x()), 4) + std::pow(std::abs(q.y() / r.y()), 4) +
         std::pow(std::abs(q.z() / r.z()), 4) - 1.0;
}

TEST(HeadMesh, TheFieldOfASphereIsItsDistance) {
  const HeadMesh m = Read(ToObj(Superellipsoid(Vec3::Constant(0.1), 2.0)));
  EXPECT_NEAR(m.cell, 0.2 / (kHeadSdfResolution - 1), 1e-12);
  Rng rng(5);
  double worst_near = 0.0, worst_over = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 q(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3));
    Vec3 n;
    const double d = m.Distance(q, &n), exact = q.norm() - 0.1;
    // Within 4 cm of the head (inside the field) it is the distance, a
    // cell at most off (at the centre's kink); beyond, never more.
    if (exact < 0.04) worst_near = std::max(worst_near, std::abs(d - exact));
    worst_over = std::max(worst_over, d - exact);
    if (q.norm() > 0.03 && exact < 0.04) {
      EXPECT_GT(n.dot(q.normalized()), 0.95) << q.transpose();
    }
  }
  EXPECT_LT(worst_near, m.cell);
  EXPECT_LT(worst_over, 0.5 * m.cell);  // measured 0.38: the chords of a convex distance
  Vec3 n;
  EXPECT_NEAR(m.Distance(Vec3::Zero(), &n), -0.1, m.cell);
  EXPECT_NEAR(m.Distance(Vec3(0.02, 0.11, 0.0), &n), std::hypot(0.02, 0.11) - 0.1, 0.25 * m.cell);
  EXPECT_NEAR(m.Distance(Vec3(0, 0, 2.0), &n), 1.9, 0.25 * m.cell);
}

TEST(HeadMesh, InsideAndOutsideOfARoundedBox) {
  const Vec3 r(0.085, 0.105, 0.1);
  const HeadMesh m = Read(ToObj(Superellipsoid(r, 4.0)));
  Rng rng(9);
  int checked = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 q(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15));
    const double f = RoundedBox(q, r);
    if (std::abs(f) < 0.3) continue;  // near the surface: the sign of a few mm
    Vec3 n;
    EXPECT_EQ(m.Distance(q, &n) < 0.0, f < 0.0) << q.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 2000);
  // The corner stands out of the ellipsoid its box inscribes (what an
  // ellipsoid head would give) by over 1 cm.
  const Vec3 corner = 0.97 * Vec3(r.x(), r.y(), r.z()) / std::pow(3.0, 0.25);
  Vec3 n;
  EXPECT_LT(m.Distance(corner, &n), 0.0);
  EXPECT_GT(corner.cwiseQuotient(r).norm() - 1.0, 0.1);
}

TEST(HeadMesh, ObjAndAsciiAndBinaryPlyGiveTheSameMesh) {
  const TestMesh t = Superellipsoid(Vec3(0.08, 0.1, 0.09), 3.0, 12, 16);
  const HeadMesh obj = Read(ToObj(t)), ascii = Read(ToPly(t, false), MeshFormat::kPly),
                 binary = Read(ToPly(t, true), MeshFormat::kPly);
  ASSERT_EQ(obj.triangles.size(), t.triangles.size());
  EXPECT_EQ(obj.triangles, ascii.triangles);
  EXPECT_EQ(obj.triangles, binary.triangles);
  for (size_t v = 0; v < obj.vertices.size(); ++v) {
    EXPECT_TRUE(obj.vertices[v].isApprox(ascii.vertices[v], 1e-6));
    EXPECT_TRUE(obj.vertices[v].isApprox(binary.vertices[v], 1e-6));
  }
}

TEST(HeadMesh, QuadsFanNegativeIndicesCountAndUnitsAreGuessed) {
  // A 20 cm cube in centimetres, its faces quads, two with negative indices.
  const std::string cube =
      "v -10 -10 -10\nv 10 -10 -10\nv 10 10 -10\nv -10 10 -10\n"
      "v -10 -10 10\nv 10 -10 10\nv 10 10 10\nv -10 10 10\n"
      "vn 0 0 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1//1 5//1 8//1 4//1\n"
      "f -7/1/1 -6 -2 -3\n";
  const HeadMesh m = Read(cube, MeshFormat::kObj, 0.0);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_NEAR((m.Max() - m.Min()).maxCoeff(), 0.2, 1e-12);  // centimetres guessed
  Vec3 n;
  EXPECT_NEAR(m.Distance(Vec3::Zero(), &n), -0.1, m.cell);
  EXPECT_NEAR(m.Distance(Vec3(0.13, 0, 0), &n), 0.03, 0.25 * m.cell);
}

TEST(HeadMesh, BadFilesNameWhatIsWrongAndAllocateNoMoreThanTheyHold) {
  auto error = [](MeshFormat f, const std::string& bytes) {
    HeadMesh m;
    const Status s = ReadHeadMesh(f, bytes, FileFrame{1.0, UpAxis::kY}, &m);
    EXPECT_FALSE(s.ok());
    return s.message();
  };
  EXPECT_NE(error(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").find("obj line 4"),
            std::string::npos);
  EXPECT_NE(error(MeshFormat::kObj, "v 0 zero 0\n").find("'zero' is not a number"),
            std::string::npos);
  EXPECT_NE(error(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("at least 4"),
            std::string::npos);
  EXPECT_NE(error(MeshFormat::kObj, ToObj(Superellipsoid(Vec3::Constant(3.0), 2.0, 6, 8)))
                .find("within 2 m"),
            std::string::npos);
  const std::string ply = ToPly(Superellipsoid(Vec3::Constant(0.1), 2.0, 6, 8), true);
  EXPECT_NE(error(MeshFormat::kPly, ply.substr(0, ply.size() - 7)).find("truncated"),
            std::string::npos);
  largest_allocation = 0;
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n0123456789";
  EXPECT_NE(error(MeshFormat::kPly, huge).find("truncated"), std::string::npos);
  EXPECT_LT(largest_allocation.load(), size_t{1} << 16);
  EXPECT_NE(error(MeshFormat::kPly, "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n")
                .find("needs a vertex and a face element"),
            std::string::npos);
}

// Hair grown on and dropped onto a rounded-box head, 1.5 s under gravity
// and a gust: with the mesh, no node goes inside it and many rest on it;
// with the ellipsoid its box inscribes in its place, hair sinks into the
// box's corners (so the check can fail).
TEST(HeadMesh, HairRestsOnAMeshHeadWithoutPassingThroughIt) {
  const Vec3 r(0.085, 0.105, 0.1);
  auto mesh = std::make_shared<HeadMesh>(Read(ToObj(Superellipsoid(r, 4.0))));
  const BodyDef body = BodyForHeadMesh(mesh);
  BodyDef ellipsoid = body;
  ellipsoid.head_mesh = nullptr;
  GroomDef g = SmallCurly(120);
  g.style = HairStyle::kStraight;
  auto settle = [&](const BodyDef& b) {
    HairModel m;
    EXPECT_TRUE(BuildModel(g, MaterialDef{}, b, &m).ok());
    HairState s = MakeRestState(m);
    s.env.wind = GustyWind(3.0);
    StepWorkspace ws(1);
    StepN(m, &s, 45, &ws);
    return s;
  };
  // The local skeleton: the hair as drawn, whose capsules the body pass
  // keeps out (a global node may dip inside while its capsules clear,
  // docs/MODEL.md 4).
  auto inside_and_resting = [&](const HairState& s, double* deepest, double* resting) {
    *deepest = 0.0;
    int near = 0;
    for (const Vec3& x : s.local) {
      Vec3 n;
      const double d = mesh->Distance(x, &n);
      *deepest = std::min(*deepest, d);
      near += d < 0.011;  // touching: a section's radius (6 mm) and the margin off
    }
    *resting = static_cast<double>(near) / s.local.size();
  };
  double deepest, resting;
  inside_and_resting(settle(body), &deepest, &resting);
  EXPECT_GT(deepest, -0.001) << "a node passed into the mesh head";
  EXPECT_GT(resting, 0.04) << "hair should lie on the head";  // measured 0.068
  inside_and_resting(settle(ellipsoid), &deepest, &resting);
  EXPECT_LT(deepest, -0.004) << "the ellipsoid should let hair into the box's corners";
}

TEST(HeadMesh, SnapshotsKeepTheMeshHead) {
  auto mesh =
      std::make_shared<HeadMesh>(Read(ToObj(Superellipsoid(Vec3(0.085, 0.105, 0.1), 4.0, 20, 32))));
  GroomDef g = SmallCurly(30);
  g.head_mesh = mesh;
  HairModel m;
  ASSERT_TRUE(BuildModel(g, MaterialDef{}, BodyForHeadMesh(mesh), &m).ok());
  HairState s = MakeRestState(m);
  StepWorkspace ws(1);
  StepN(m, &s, 5, &ws);
  HairModel m2;
  HairState s2;
  ASSERT_TRUE(DeserializeSnapshot(SerializeSnapshot(m, s), &m2, &s2).ok());
  ASSERT_NE(m2.body.head_mesh, nullptr);
  EXPECT_EQ(m2.body.head_mesh->triangles, mesh->triangles);
  EXPECT_EQ(m2.body.head_mesh->distance, mesh->distance);
  StepN(m, &s, 10, &ws);
  StepWorkspace ws2(1);
  StepN(m2, &s2, 10, &ws2);
  for (size_t n = 0; n < s.x.size(); ++n) ASSERT_EQ(s.x[n], s2.x[n]) << n;
}

}  // namespace
}  // namespace hairsim::test
