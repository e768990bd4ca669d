// Captured hair as real tools write it, generated here: hairutil's hapPLY
// layout (float x, y, z, uchar colour, a strand element of ushort nsegs
// and an edge element), edge-only PLY, a .hair whose header thickness is
// one file unit, and .data; strands of 5 to 21 points in millimetres, +X
// up, away from the origin, on a trimesh-style head mesh (float x, y, z,
// double s, t; open at the neck). They read alike, import with nothing
// guessed wrong, and rest where they were captured.
#include <gtest/gtest.h>

#include <cstring>

#include "hairsim/sim/geometry.h"
#include "hairsim/sim/groom_import.h"
#include "hairsim/sim/hair_file.h"
#include "hairsim/sim/head_mesh.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"
#include "tests/mesh_fixture.h"

namespace hairsim {
namespace {

const Vec3 kHeadRadii(0.085, 0.1, 0.095);  // m, the capture's head in its own frame
const Vec3 kWhere(150.0, 130.0, 120.0);    // mm: where the capture's head centre is

// A head-frame point (m, +Y up) as the capture writes it: mm, +X up, moved.
Vec3 ToCapture(const Vec3& h) {
  return 1000.0 * Vec3(h.y(), -h.x(), h.z()) + kWhere;
}

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

// `count` strands lying 5% over the head's ellipsoid from roots on a part
// of the scalp (fringe: the front top; crown: the top), each running down
// the head, of 5 to 21 points and uneven lengths.
StrandSet Capture(bool fringe, int count) {
  StrandSet out;
  for (int s = 0; s < count; ++s) {
    const double u = (s + 0.5) / count;
    const double phi = fringe ? kPi / 2 + 0.9 * (u - 0.5) : 2.4 * s;  // azimuth from +X to +Z
    const double theta0 = fringe ? 0.55 + 0.15 * std::fmod(7.3 * u, 1.0) : 0.35 * std::sqrt(u);
    const int points = 5 + (s * 7) % 17;
    const double reach = 0.4 + 0.5 * std::fmod(3.7 * u, 1.0);  // rad of polar angle
    out.points_per_strand.push_back(points);
    for (int k = 0; k < points; ++k) {
      const double th = theta0 + reach * k / (points - 1);
      const Vec3 dir(std::sin(th) * std::cos(phi), std::cos(th), std::sin(th) * std::sin(phi));
      const Vec3 p = ToCapture(1.05 * dir.cwiseProduct(kHeadRadii));
      for (int d = 0; d < 3; ++d) out.position.push_back(static_cast<float>(p[d]));
    }
  }
  return out;
}

// hapPLY as hairutil writes it: vertex x, y, z float and red, green, blue
// uchar; strand ushort nsegs (when `counts`); edge int vertex1, vertex2.
std::string HapplyPly(const StrandSet& s, bool counts) {
  const size_t points = s.PointCount();
  size_t edges = 0;
  for (int n : s.points_per_strand) edges += n - 1;
  std::string out =
      "ply\nformat binary_little_endian 1.0\n"
      "comment Written with hapPLY (https://github.com/nmwsharp/happly)\n";
  out += "element vertex " + std::to_string(points) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (counts)
    out += "element strand " + std::to_string(s.StrandCount()) + "\nproperty ushort nsegs\n";
  out += "element edge " + std::to_string(edges) +
         "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (size_t p = 0; p < points; ++p) {
    for (int d = 0; d < 3; ++d) Put(&out, s.position[3 * p + d]);
    Put(&out, uint8_t{40}), Put(&out, uint8_t{139}), Put(&out, uint8_t{94});
  }
  if (counts)
    for (int n : s.points_per_strand) Put(&out, static_cast<uint16_t>(n - 1));
  int at = 0;
  for (int n : s.points_per_strand) {
    for (int k = 0; k + 1 < n; ++k) Put(&out, int32_t{at + k}), Put(&out, int32_t{at + k + 1});
    at += n;
  }
  return out;
}

// A .hair as cyHairFile writes one without a thickness array: segments
// and points, the header's default thickness 1 (a file unit: 1 mm here).
std::string CyHairDefaultThickness(const StrandSet& s) {
  std::string out = "HAIR";
  Put(&out, static_cast<uint32_t>(s.StrandCount()));
  Put(&out, static_cast<uint32_t>(s.PointCount()));
  Put(&out, uint32_t{1 | 2});  // segments, points
  Put(&out, uint32_t{0});
  for (float v : {1.0f, 0.0f, 1.0f, 1.0f, 1.0f}) Put(&out, v);
  out.append(88, '\0');
  for (int n : s.points_per_strand) Put(&out, static_cast<uint16_t>(n - 1));
  for (float v : s.position) Put(&out, v);
  return out;
}

// The head as trimesh writes a PLY: float x, y, z, double s, t, faces as
// uchar-counted int lists; the neck left open (no bottom cap).
std::string TrimeshHead() {
  const test::TestMesh m = test::Superellipsoid(kHeadRadii, 2.0);
  const int bottom = static_cast<int>(m.vertices.size()) - 1;
  std::vector<std::array<int, 3>> faces;
  for (const auto& t : m.triangles)
    if (t[0] != bottom) faces.push_back(t);
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment https://github.com/mikedh/trimesh\n";
  out += "element vertex " + std::to_string(m.vertices.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty double s\n"
         "property double t\nelement face " +
         std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& v : m.vertices) {
    const Vec3 c = ToCapture(v);
    for (int d = 0; d < 3; ++d) Put(&out, static_cast<float>(c[d]));
    Put(&out, 0.5), Put(&out, 0.5);
  }
  for (const auto& t : faces) {
    Put(&out, uint8_t{3});
    for (int v : t) Put(&out, int32_t{v});
  }
  return out;
}

TEST(CaptureImport, RealToolsLayoutsReadAsTheSameStrands) {
  const StrandSet strands = Capture(true, 100);
  StrandSet ply, edges, hair, data;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, HapplyPly(strands, true), &ply).ok());
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, HapplyPly(strands, false), &edges).ok());
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kCyHair, CyHairDefaultThickness(strands), &hair).ok());
  std::string bytes;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kUscData, strands, &bytes).ok());
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kUscData, bytes, &data).ok());
  for (const StrandSet* s : {&ply, &edges, &hair, &data}) {
    EXPECT_EQ(s->points_per_strand, strands.points_per_strand);
    EXPECT_EQ(s->position, strands.position);
  }
  ASSERT_EQ(ply.color.size(), ply.position.size());
  EXPECT_FLOAT_EQ(ply.color[1], 139.0f / 255.0f);
  EXPECT_EQ(hair.default_thickness, 1.0f);
  EXPECT_TRUE(hair.thickness.empty());
}

// A partial capture, on its own head mesh or none: millimetres and +X up
// guessed; the mesh turned and moved with the hair, or the default head
// placed under the roots; at rest the wisps' roots lie within a wisp
// radius of their strands' mapped roots. Returns the most a drawn tip
// moves in 2 s of calm (m). Wisps of 10 strands on the mesh; without one,
// as the service groups them (300 strands: one a wisp).
double TipMoveAtRest(bool fringe, bool mesh, HairInteraction interaction) {
  StrandSet strands;
  EXPECT_TRUE(
      ReadHairFile(HairFileFormat::kCyHair, CyHairDefaultThickness(Capture(fringe, 300)), &strands)
          .ok());
  FileFrame frame = GuessHairFrame(strands, 0.0, UpAxis::kAuto);
  EXPECT_EQ(frame.scale, 0.001);
  EXPECT_EQ(frame.up, UpAxis::kX);
  auto head_mesh = std::make_shared<HeadMesh>();
  BodyDef head;
  ImportOptions o;
  o.strands_per_wisp = mesh ? 10 : 0;
  if (mesh) {
    EXPECT_TRUE(PlaceHeadMesh(MeshFormat::kPly, TrimeshHead(), &frame, head_mesh.get()).ok());
    head = BodyForHeadMesh(head_mesh);
    o.frame = &frame;
    o.head = &head;
  }
  ImportedGroom g;
  EXPECT_TRUE(WispsFromStrands(strands, o, &g).ok());
  if (!mesh) {
    head = g.body;
    frame = g.report.frame;
    // The capture's head is the default's size: it is found so.
    EXPECT_LT((head.head_radii - BodyDef{}.head_radii).norm(), 0.003);
  }
  EXPECT_LT((head.head_center - BodyDef{}.head_center).norm(), 0.01);
  EXPECT_GT(head.head_center.y(), head.neck.a.y());  // the neck under the head
  EXPECT_EQ(g.strands, 300);
  EXPECT_EQ(g.nwisp, mesh ? 30 : 300);
  EXPECT_EQ(g.report.fibre_radius, MaterialDef{}.strand_radius);  // 1 mm is no fibre
  GroomDef def = ImportedGroomDef(std::make_shared<ImportedGroom>(g), 1);
  if (mesh) def.head_mesh = head_mesh;
  MaterialDef material;
  material.hair_interaction = interaction;
  HairModel m;
  if (!BuildModel(def, material, head, &m).ok()) {
    ADD_FAILURE() << "BuildModel";
    return 1e9;
  }
  HairState s = MakeRestState(m);
  StrandGeometry rest, later;
  BuildStrandGeometry(m, s, 1, nullptr, &rest);
  for (int w = 0; w < m.nwisp; ++w) {
    double nearest = 1e9;
    size_t first = 0;
    for (int k = 0; k < strands.StrandCount(); first += strands.points_per_strand[k], ++k)
      nearest = std::min(
          nearest, (frame.Apply(Vec3(strands.position[3 * first], strands.position[3 * first + 1],
                                     strands.position[3 * first + 2])) -
                    m.rest_position[m.Node(w, 0)])
                       .norm());
    EXPECT_LT(nearest, m.dry_radius[m.Node(w, 1)] + 0.002) << "wisp " << w;
  }
  StepWorkspace ws(2);
  for (int k = 0; k < 60; ++k) EXPECT_TRUE(Step(m, StepOptions{}, &ws, &s, nullptr).ok());
  BuildStrandGeometry(m, s, 1, nullptr, &later);
  double moved = 0.0;
  const int vps = rest.verts_per_strand;
  for (int k = 0; k < rest.strand_count; ++k) {
    if (rest.radius[k] == 0.0f) continue;
    const size_t tip = (static_cast<size_t>(k) * vps + vps - 1) * 3;
    const Vec3 a(rest.position[tip], rest.position[tip + 1], rest.position[tip + 2]);
    const Vec3 b(later.position[tip], later.position[tip + 1], later.position[tip + 2]);
    moved = std::max(moved, (a - b).norm());
  }
  return moved;
}

// With the service's hair interaction (volumetric), both captures hold,
// on their own head mesh or on the head placed under them: no tip moves
// 2 cm.
TEST(CaptureImport, PartialCapturesRestWhereCaptured) {
  for (const bool mesh : {true, false}) {
    for (const bool fringe : {true, false}) {
      SCOPED_TRACE(testing::Message()
                   << (fringe ? "fringe" : "crown") << (mesh ? " on its mesh" : ""));
      EXPECT_LT(TipMoveAtRest(fringe, mesh, HairInteraction::kVolumetric), 0.02);
    }
  }
}

// Pairwise contacts hold the fringe too. (A crown's wisps overlap where
// the strands converge, and pairwise contacts push them apart: tips move
// up to 3 cm there.)
TEST(CaptureImport, FringeRestsWithPairwiseContacts) {
  EXPECT_LT(TipMoveAtRest(true, true, HairInteraction::kPairwise), 0.02);
}

}  // namespace
}  // namespace hairsim
