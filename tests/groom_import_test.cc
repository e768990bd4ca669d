// Real hair in: strands made into wisps, a model built from them, and the
// strands drawn back out.
#include "hairsim/sim/groom_import.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "hairsim/sim/geometry.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/snapshot.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"
#include "sim/src/collision.h"

namespace hairsim {
namespace {

// A grid of rows x cols wisps hanging in front of the default head (clear
// of the body), each of `per` strands: a curling skeleton (nnode points,
// equally spaced along it) and each strand a fixed offset from it within
// 4 mm. Roots 3 cm apart: wisps that cannot be confused. Strand s belongs
// to wisp s / per.
StrandSet GridOfWisps(int rows, int cols, int per, int nnode) {
  StrandSet out;
  const BodyDef body;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      for (int k = 0; k < per; ++k) {
        const Vec3 root =
            body.head_center + Vec3(0.03 * (c - 0.5 * (cols - 1)), body.head_radii.y(),
                                    0.35 + 0.03 * (r - 0.5 * (rows - 1)));
        const double a = 2.0 * kPi * k / per;
        const Vec3 off(0.004 * std::cos(a) * (k % 2 ? 1.0 : 0.5), 0.0,
                       0.004 * std::sin(a) * (k % 2 ? 1.0 : 0.5));
        out.points_per_strand.push_back(nnode);
        for (int i = 0; i < nnode; ++i) {
          // Straight down from the root, curling 1 cm about the vertical.
          const double s = 0.02 * i, ang = 2.0 * kPi * s / 0.1;
          const double curl = 0.01;  // a helix: points equally spaced along it
          const Vec3 p = root + off + Vec3(curl * std::cos(ang), -s, curl * std::sin(ang));
          for (int d = 0; d < 3; ++d) out.position.push_back(static_cast<float>(p[d]));
        }
      }
  return out;
}

// A file's point where the import put it (ImportReport::frame).
Vec3 Mapped(const ImportedGroom& g, const float* p) {
  return g.report.frame.Apply(Vec3(p[0], p[1], p[2]));
}

GroomDef ImportedGroomDef(const ImportedGroom& g) {
  return ImportedGroomDef(std::make_shared<ImportedGroom>(g), 1);
}

// A generated groom's rendered strands at rest (`subdivisions` curve points
// per segment), as a file would hold them; *model is the groom's.
StrandSet GeneratedStrands(const std::string& preset, uint64_t seed, int subdivisions,
                           HairModel* model) {
  GroomDef generated;
  EXPECT_TRUE(GroomPreset(preset, seed, &generated).ok());
  EXPECT_TRUE(BuildModel(generated, MaterialDef{}, BodyDef{}, model).ok());
  StrandGeometry drawn;
  BuildStrandGeometry(*model, MakeRestState(*model), subdivisions, nullptr, &drawn);
  StrandSet out;
  out.points_per_strand.assign(drawn.strand_count, drawn.verts_per_strand);
  out.position = std::move(drawn.position);
  return out;
}

// The strands imported in wisps of `per` and skeletons of `nnode`, built
// into a model.
HairModel ImportedModel(const StrandSet& strands, int per, int nnode) {
  ImportOptions o;
  o.strands_per_wisp = per;
  o.nodes_per_skeleton = nnode;
  ImportedGroom g;
  EXPECT_TRUE(WispsFromStrands(strands, o, &g).ok());
  HairModel m;
  EXPECT_TRUE(BuildModel(ImportedGroomDef(g), MaterialDef{}, BodyDef{}, &m).ok());
  return m;
}

TEST(GroomImport, StrandsGroupIntoTheWispsTheyCameFrom) {
  const int per = 8, nnode = 12;
  const StrandSet strands = GridOfWisps(4, 4, per, nnode);
  ImportOptions o;
  o.scale = 1.0;
  o.strands_per_wisp = per;
  o.nodes_per_skeleton = nnode;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(strands, o, &g).ok());
  ASSERT_EQ(g.nwisp, 16);
  EXPECT_EQ(g.strands, 16 * per);
  // Each imported wisp's skeleton is one source wisp's mean: its root within
  // a millimetre of that wisp's root centre, a different source each time.
  std::set<int> sources;
  for (int w = 0; w < g.nwisp; ++w) {
    const Vec3 root = g.skeleton[static_cast<size_t>(w) * nnode];
    int best = -1;
    double best_d = 1e9;
    for (int src = 0; src < 16; ++src) {
      const float* p = &strands.position[static_cast<size_t>(src) * per * nnode * 3];
      Vec3 mean = Vec3::Zero();
      for (int k = 0; k < per; ++k)
        mean += Vec3(p[k * nnode * 3], p[k * nnode * 3 + 1], p[k * nnode * 3 + 2]) / per;
      const Vec3 at = g.report.frame.Apply(mean);
      if ((at - root).norm() < best_d) best_d = (at - root).norm(), best = src;
    }
    EXPECT_LT(best_d, 1e-3) << "wisp " << w;
    sources.insert(best);
  }
  EXPECT_EQ(sources.size(), 16u);
}

// Imported, built into a model and drawn at rest with one curve point per
// node, the strands come back where the file had them.
TEST(GroomImport, AModelOfImportedHairDrawsTheFilesStrandsAtRest) {
  const int per = 6, nnode = 10;
  const StrandSet strands = GridOfWisps(2, 3, per, nnode);
  ImportOptions o;
  o.strands_per_wisp = per;
  o.nodes_per_skeleton = nnode;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(strands, o, &g).ok());
  EXPECT_EQ(g.scale, 1.0);  // a 20 cm groom: metres
  HairModel m;
  ASSERT_TRUE(BuildModel(ImportedGroomDef(g), MaterialDef{}, g.body, &m).ok());
  const HairState s = MakeRestState(m);
  StrandGeometry drawn;
  BuildStrandGeometry(m, s, 1, nullptr, &drawn);
  ASSERT_EQ(drawn.strand_count, static_cast<int>(strands.points_per_strand.size()));
  // Every file strand is one drawn strand (in some slot), point for point,
  // where the import's frame maps it.
  int matched = 0;
  for (int f = 0; f < drawn.strand_count; ++f) {
    const float* a = &strands.position[static_cast<size_t>(f) * nnode * 3];
    for (int d = 0; d < drawn.strand_count; ++d) {
      const float* b = &drawn.position[static_cast<size_t>(d) * nnode * 3];
      double worst = 0;
      for (int k = 0; k < nnode; ++k)
        worst = std::max(worst, (Mapped(g, a + 3 * k) - Vec3(b[3 * k], b[3 * k + 1], b[3 * k + 2]))
                                    .cwiseAbs()
                                    .maxCoeff());
      if (worst < 1e-5) {
        ++matched;
        break;
      }
    }
  }
  EXPECT_EQ(matched, drawn.strand_count);
}

TEST(GroomImport, UnitsAreGuessedAndZUpTurnedToYUp) {
  StrandSet cm = GridOfWisps(1, 2, 4, 6);
  for (float& v : cm.position) v *= 100.0f;  // centimetres
  ImportOptions o;
  o.strands_per_wisp = 4;
  o.nodes_per_skeleton = 6;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(cm, o, &g).ok());
  EXPECT_DOUBLE_EQ(g.scale, 0.01);
  // +Z up: hair hanging along -z in the file hangs along -y here.
  StrandSet z_up;
  z_up.points_per_strand = {3};
  z_up.position = {0.5f, 0, 0.2f, 0.5f, 0, 0.1f, 0.5f, 0, 0.0f};  // beside the head
  o.up = UpAxis::kZ;
  o.strands_per_wisp = 1;
  o.nodes_per_skeleton = 3;
  ASSERT_TRUE(WispsFromStrands(z_up, o, &g).ok());
  EXPECT_EQ(g.report.frame.up, UpAxis::kZ);
  EXPECT_FALSE(g.report.up_guessed);
  EXPECT_NEAR(g.skeleton[0].y() - g.skeleton[2].y(), 0.2, 1e-6);
  // Left to the guess, the hair's fall tells the same.
  o.up = UpAxis::kAuto;
  ASSERT_TRUE(WispsFromStrands(z_up, o, &g).ok());
  EXPECT_EQ(g.report.frame.up, UpAxis::kZ);
  EXPECT_TRUE(g.report.up_guessed);
}

TEST(GroomImport, ShortWispsLeaveSlotsThatAreNotDrawnAndBadInputIsNamed) {
  StrandSet strands = GridOfWisps(1, 2, 5, 6);  // 10 strands in wisps of 4: 4, 3, 3
  ImportOptions o;
  o.strands_per_wisp = 4;
  o.nodes_per_skeleton = 6;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(strands, o, &g).ok());
  EXPECT_EQ(g.nwisp, 3);
  HairModel m;
  ASSERT_TRUE(BuildModel(ImportedGroomDef(g), MaterialDef{}, BodyDef{}, &m).ok());
  StrandGeometry drawn;
  BuildStrandGeometry(m, MakeRestState(m), 2, nullptr, &drawn);
  int shown = 0;
  for (float r : drawn.radius) shown += r > 0.0f;
  EXPECT_EQ(shown, 10);
  EXPECT_EQ(drawn.strand_count, 12);

  auto message = [&](const StrandSet& s, const ImportOptions& opt) {
    ImportedGroom out;
    const Status st = WispsFromStrands(s, opt, &out);
    EXPECT_FALSE(st.ok());
    return st.message();
  };
  EXPECT_NE(message(StrandSet{}, o).find("no strand"), std::string::npos);
  ImportOptions bad = o;
  bad.strands_per_wisp = 257;
  EXPECT_NE(message(strands, bad).find("strands_per_wisp"), std::string::npos);
  bad = o;
  bad.scale = 1000.0;  // 20 cm of hair become 200 m
  EXPECT_NE(message(strands, bad).find("set scale"), std::string::npos);
  // A model whose counts disagree with the import is refused, not built.
  GroomDef def = ImportedGroomDef(g);
  def.wisp_count = 4;
  HairModel unused;
  EXPECT_FALSE(BuildModel(def, MaterialDef{}, BodyDef{}, &unused).ok());
}

// Hair rooted on a head 1.2 times the default's, 3 cm to the side and 2 cm
// up: the default head is fitted to it (scaled and moved, neck and
// shoulders with it), and the hair rests outside it. Roots that lie on no
// head (the grid in front of the face) keep the default body.
TEST(GroomImport, TheHeadIsFittedToTheRoots) {
  const BodyDef ref;
  const double s = 1.2, lift = 0.006 + 0.001;
  const Vec3 at(0.03, 0.02, 0.0);
  StrandSet strands;
  for (int k = 0; k < 200; ++k) {
    // Roots over the top of the scaled head (y above its centre), lifted.
    const double polar = 1.2 * std::acos(1.0 - (k + 0.5) / 200.0), az = 2.4 * k;
    const Vec3 unit(std::sin(polar) * std::cos(az), std::cos(polar),
                    std::sin(polar) * std::sin(az));
    const Vec3 root =
        at + ref.head_center + unit.cwiseProduct(s * ref.head_radii + Vec3::Constant(lift));
    strands.points_per_strand.push_back(3);
    for (int i = 0; i < 3; ++i) {
      const Vec3 p = root + (0.02 * i) * unit;  // straight out of the scalp
      for (int d = 0; d < 3; ++d) strands.position.push_back(static_cast<float>(p[d]));
    }
  }
  ImportOptions o;
  o.scale = 1.0;
  o.strands_per_wisp = 1;
  o.nodes_per_skeleton = 3;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(strands, o, &g).ok());
  ASSERT_TRUE(g.head_fitted);
  // The hair and its head moved together to where the default head is.
  EXPECT_EQ(g.body.head_center, ref.head_center);
  EXPECT_LT((g.report.frame.offset + at).norm(), 0.004);
  EXPECT_NEAR(g.body.head_radii.y(), s * ref.head_radii.y(), 0.006);
  EXPECT_NEAR(g.body.neck.radius, s * ref.neck.radius, 0.004);
  EXPECT_LT((g.body.neck.a - (ref.head_center + s * (ref.neck.a - ref.head_center))).norm(), 0.006);
  // A generated groom's own strands find the head they were grown on.
  HairModel m;
  const StrandSet own = GeneratedStrands("curly-medium", 3, 1, &m);
  o.strands_per_wisp = m.nstrand;
  o.nodes_per_skeleton = m.nnode;
  ImportedGroom back;
  ASSERT_TRUE(WispsFromStrands(own, o, &back).ok());
  ASSERT_TRUE(back.head_fitted);
  EXPECT_LT((back.body.head_center - ref.head_center).norm(), 0.01);
  EXPECT_NEAR(back.body.head_radii.y(), ref.head_radii.y(), 0.01);
  ImportedGroom grid;
  o.strands_per_wisp = 1;
  o.nodes_per_skeleton = 3;
  // Roots on no head: the default head under them, shrunk clear of the
  // hair that hangs through it.
  ASSERT_TRUE(WispsFromStrands(GridOfWisps(2, 2, 4, 6), o, &grid).ok());
  EXPECT_FALSE(grid.head_fitted);
  EXPECT_LE(grid.body.head_radii.y(), ref.head_radii.y());
  const PosedBody body(grid.body, HeadPose{});
  Vec3 n;
  for (const Vec3& p : grid.skeleton) EXPECT_GT(HeadSignedDistance(body, p, &n), 0.0);
}

// A generated groom's own strands, imported, rest as it did: nothing starts
// inside the body (where the file has strands on the scalp the skeleton is
// lifted clear), and after a second no wisp has sprung up (its tip within
// 2 cm of where it hung; before the lift, wisps rose by up to 33 cm).
TEST(GroomImport, ImportedCurlyHairRestsOnTheHeadAsItWasGrown) {
  HairModel source;
  const StrandSet strands = GeneratedStrands("curly-long", 5, 4, &source);
  ImportOptions o;
  o.strands_per_wisp = source.nstrand;
  ImportedGroom g;
  ASSERT_TRUE(WispsFromStrands(strands, o, &g).ok());
  GroomDef def = ImportedGroomDef(g);
  HairModel m;
  ASSERT_TRUE(BuildModel(def, MaterialDef{}, g.body, &m).ok());
  HairState s = MakeRestState(m);
  EXPECT_LT(MaxBodyPenetration(m, s), 1e-4);
  std::vector<double> hung(m.nwisp);
  for (int w = 0; w < m.nwisp; ++w) hung[w] = s.x[m.Node(w, m.nnode - 1)].y();
  StepWorkspace ws(2);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(Step(m, StepOptions{}, &ws, &s, nullptr).ok());
  double rose = 0;
  for (int w = 0; w < m.nwisp; ++w)
    rose = std::max(rose, s.x[m.Node(w, m.nnode - 1)].y() - hung[w]);
  EXPECT_LT(rose, 0.02);
}

// A session of imported hair survives a snapshot: the same strands drawn,
// and a snapshot cut inside the imported groom is refused.
TEST(GroomImport, ASnapshotKeepsTheImportedGroom) {
  const HairModel m = ImportedModel(GridOfWisps(2, 2, 5, 8), 5, 8);
  const HairState s = MakeRestState(m);
  const std::string bytes = SerializeSnapshot(m, s);
  HairModel back;
  HairState back_state;
  ASSERT_TRUE(DeserializeSnapshot(bytes, &back, &back_state).ok());
  ASSERT_NE(back.groom.imported, nullptr);
  StrandGeometry a, b;
  BuildStrandGeometry(m, s, 2, nullptr, &a);
  BuildStrandGeometry(back, back_state, 2, nullptr, &b);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(SerializeSnapshot(back, back_state), bytes);
  // The imported arrays start after the definitions: cut in their middle.
  const size_t state_bytes = SerializeState(s).size() + 8;
  const std::string cut = bytes.substr(0, (bytes.size() - state_bytes) / 2 + 200);
  EXPECT_FALSE(DeserializeSnapshot(cut, &back, &back_state).ok());
}

// Imported hair simulates: it steps a second without diverging and hangs.
TEST(GroomImport, ImportedHairSteps) {
  const HairModel m = ImportedModel(GridOfWisps(3, 3, 4, 12), 4, 12);
  HairState s = MakeRestState(m);
  StepWorkspace ws(2);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(Step(m, StepOptions{}, &ws, &s, nullptr).ok());
  for (const Vec3& x : s.x) ASSERT_TRUE(x.allFinite());
  EXPECT_LT(s.x[m.Node(0, 11)].y(), s.x[m.Node(0, 0)].y());
}

}  // namespace
}  // namespace hairsim
