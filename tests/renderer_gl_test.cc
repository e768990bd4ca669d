// Renderer tests on the real GL path (llvmpipe in CI). Label: gl.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "hairsim/renderer/egl_context.h"
#include "hairsim/renderer/encode.h"
#include "hairsim/renderer/gl_renderer.h"
#include "hairsim/renderer/render_pool.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/substances.h"
#include "sim_fixture.h"

namespace hairsim {
namespace {

// BodyShowsThrough's answer.
struct ShowThrough {
  std::vector<double> share;
  int strand_stride = 0;
};

class RendererGLTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Status s = RenderPool::Create(2, "auto", &pool_);
    ASSERT_TRUE(s.ok()) << s.message();
    GroomDef g = MakeGroomDef(HairStyle::kCurly, HairLength::kMedium, 2);
    g.wisp_count = 160;
    g.strands_per_wisp = 12;
    g.children_per_wisp = 0;  // children have tests of their own
    model_ = new HairModel(test::MakeModel(g));
  }
  static void TearDownTestSuite() {
    pool_.reset();
    delete model_;
  }

  static RenderScene SceneFor(const HairState& s, const StrandGeometry* g, NamedView view,
                              int w = 200, int h = 150) {
    RenderScene sc;
    sc.strands = g;
    sc.body = MakeBodyMesh(model_->body, s.head_pose);
    sc.camera = NamedCamera(view, Vec3(0, -0.05, 0), 0.9);
    sc.width = w;
    sc.height = h;
    sc.shadow_size = 256;
    return sc;
  }
  // The golden image's scene: the back of the head wet, seen three-quarters.
  static RenderScene WetBackScene(StrandGeometry* g, int w, int h) {
    HairState s = MakeRestState(*model_);
    EXPECT_TRUE(ApplyWater(*model_, Region::Section(ScalpSection::kBack), 1.0, &s, nullptr).ok());
    BuildStrandGeometry(*model_, s, 3, nullptr, g);
    return SceneFor(s, g, NamedView::kThreeQuarter, w, h);
  }
  static Image Render(const RenderScene& sc) {
    Image img;
    const Status s = pool_->Render(sc, &img, nullptr);
    EXPECT_TRUE(s.ok()) << s.message();
    return img;
  }
  static double Luma(const Image& im, size_t p) {
    return 0.2126 * im.rgba[p * 4] + 0.7152 * im.rgba[p * 4 + 1] + 0.0722 * im.rgba[p * 4 + 2];
  }
  // Pixels where the hair changed the body-and-background image.
  static std::vector<char> HairMask(const Image& with, const Image& without) {
    std::vector<char> m(static_cast<size_t>(with.width) * with.height);
    for (size_t p = 0; p < m.size(); ++p)
      for (int c = 0; c < 3; ++c)
        if (std::abs(with.rgba[p * 4 + c] - without.rgba[p * 4 + c]) > 4) m[p] = 1;
    return m;
  }
  static double Fraction(const std::vector<char>& m) {
    size_t n = 0;
    for (char c : m) n += c;
    return static_cast<double>(n) / m.size();
  }

  // Frame b covers as much of the frame as a does with hair (within 5%;
  // hair: where either changes `bare`, the frame without it) and keeps its
  // tone (mean luma there within 3 levels).
  static void ExpectSameCoverageAndTone(const Image& a, const Image& b, const Image& bare) {
    const std::vector<char> ma = HairMask(a, bare), mb = HairMask(b, bare);
    EXPECT_NEAR(Fraction(mb) / Fraction(ma), 1.0, 0.05);
    double la = 0, lb = 0;
    size_t n = 0;
    for (size_t p = 0; p < ma.size(); ++p)
      if (ma[p] || mb[p]) la += Luma(a, p), lb += Luma(b, p), ++n;
    ASSERT_GT(n, 0u);
    EXPECT_NEAR(la / n, lb / n, 3.0);  // 8-bit levels
  }

  // How much of the body shows through m's hair at rest seen from `camera`
  // (w x h pixels), per pixel where the body is seen: drawn once with skin
  // and once with a green body, the change against the bare body's change.
  // `hair_only`: only pixels the hair changes.
  static ShowThrough BodyShowsThrough(const HairModel& m, const Camera& camera, int w, int h,
                                      bool hair_only) {
    const HairState s = MakeRestState(m);
    StrandGeometry g;
    BuildStrandGeometry(m, s, 3, nullptr, &g);
    RenderScene skin;
    skin.strands = &g;
    skin.body = MakeBodyMesh(m.body, s.head_pose);
    skin.camera = camera;
    skin.width = w;
    skin.height = h;
    RenderScene green = skin, bare_skin = skin, bare_green = skin;
    green.body.color = bare_green.body.color = Vec3(0.05, 0.6, 0.05);
    bare_skin.strands = bare_green.strands = nullptr;
    ShowThrough out;
    RenderTimings t;
    Image a;
    EXPECT_TRUE(pool_->Render(skin, &a, &t).ok());
    out.strand_stride = t.strand_stride;
    const Image b = Render(green), c = Render(bare_skin), d = Render(bare_green);
    for (size_t p = 0; p < a.rgba.size() / 4; ++p) {
      const double body = std::abs(Luma(c, p) - Luma(d, p));
      const double hair = std::abs(Luma(a, p) - Luma(c, p));
      if (body > 40 && (!hair_only || hair > 20))
        out.share.push_back(std::abs(Luma(a, p) - Luma(b, p)) / body);
    }
    return out;
  }

  // Four threads each render `frames` frames through the pool, thread t's
  // k-th of scenes[(t + k) % size]: none may fail or differ from its scene
  // drawn alone first.
  static void ExpectTheSameFramesFromFourThreads(const std::vector<RenderScene>& scenes,
                                                 int frames) {
    std::vector<Image> reference;
    for (const RenderScene& sc : scenes) reference.push_back(Render(sc));
    std::vector<std::thread> threads;
    std::vector<int> mismatches(4, 0), failures(4, 0);
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (int k = 0; k < frames; ++k) {
          const size_t i = static_cast<size_t>(t + k) % scenes.size();
          Image img;
          if (!pool_->Render(scenes[i], &img, nullptr).ok())
            ++failures[t];
          else if (img.rgba != reference[i].rgba)
            ++mismatches[t];
        }
      });
    for (auto& th : threads) th.join();
    for (int t = 0; t < 4; ++t) {
      EXPECT_EQ(failures[t], 0);
      EXPECT_EQ(mismatches[t], 0);
    }
  }

  static std::unique_ptr<RenderPool> pool_;
  static HairModel* model_;
};
std::unique_ptr<RenderPool> RendererGLTest::pool_;
HairModel* RendererGLTest::model_ = nullptr;

// n identical straight strands across the view, no body: their weighted
// average is one strand's colour however many there are.
StrandGeometry StackedStrands(int n) {
  StrandGeometry g;
  g.strand_count = n;
  g.verts_per_strand = 9;
  for (int s = 0; s < n; ++s) {
    g.radius.push_back(1e-3f);  // drawn about a pixel wide: opaque after a few
    g.color.insert(g.color.end(), {0.4f, 0.2f, 0.1f});
    for (int v = 0; v < g.verts_per_strand; ++v) {
      g.position.insert(g.position.end(), {-0.2f + 0.05f * v, 0.0f, 0.0f});
      g.wetness.push_back(0.0f);
    }
  }
  return g;
}

// Per pixel the weight and optical depth share one word of two 16-bit sums
// with carry counts: thousands of strands on one pixel overflow both halves
// many times over and must still decode to the colour of a few.
TEST_F(RendererGLTest, ThousandsOfStrandsOnOnePixelKeepTheirColour) {
  RenderScene sc;
  sc.camera.eye = Vec3(0, 0, 1.0);
  sc.camera.target = Vec3::Zero();
  sc.width = 64;
  sc.height = 48;
  sc.shadows = false;
  const StrandGeometry few = StackedStrands(40), many = StackedStrands(4000);
  sc.strands = &few;
  const Image a = Render(sc);
  sc.strands = &many;
  const Image b = Render(sc);
  const size_t centre = static_cast<size_t>(sc.height / 2) * sc.width + sc.width / 2;
  int on_strand = 0;
  for (size_t p : {centre, centre - sc.width}) {  // the line lies on a pixel boundary
    if (a.rgba[p * 4 + 2] > 200) continue;        // background (the hair has little blue)
    ++on_strand;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.rgba[p * 4 + c], b.rgba[p * 4 + c], 2) << c;
  }
  EXPECT_GE(on_strand, 1);
}

TEST_F(RendererGLTest, HairCoversASensibleFractionFromEveryNamedView) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 3, nullptr, &g);
  for (NamedView v : {NamedView::kFront, NamedView::kBack, NamedView::kLeft, NamedView::kRight,
                      NamedView::kThreeQuarter}) {
    const Image with = Render(SceneFor(s, &g, v));
    const Image without = Render(SceneFor(s, nullptr, v));
    const double f = Fraction(HairMask(with, without));
    EXPECT_GT(f, 0.05) << NamedViewName(v);
    EXPECT_LT(f, 0.8) << NamedViewName(v);
  }
}

TEST_F(RendererGLTest, NothingIsDrawnWhenTheCameraLooksAway) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 3, nullptr, &g);
  RenderScene sc = SceneFor(s, &g, NamedView::kFront);
  sc.camera.target = sc.camera.eye + (sc.camera.eye - sc.camera.target);  // look away from the head
  const Image img = Render(sc);
  const uint8_t bg = static_cast<uint8_t>(
      std::lround(255.0 * (1.055 * std::pow(sc.background.x(), 1 / 2.4) - 0.055)));
  for (size_t p = 0; p < img.rgba.size() / 4; ++p)
    ASSERT_NEAR(img.rgba[p * 4], bg, 1) << "pixel " << p;
}

// The body's anti-aliased silhouette over the background. The resolved
// body colour is premultiplied by its coverage a (the mean of the samples,
// the uncovered ones zero), so over a black and a white background a pixel
// reads P and (1 - a) + P: the body's own colour there is P / a, as on the
// covered pixel next to it. Weighting P by a once more darkened every
// silhouette (P / a came out ~a times the body's colour). Both composites:
// the GL one (no strands) and the C++ one (a strand out of the view).
TEST_F(RendererGLTest, BodySilhouettesBlendByCoverageOnce) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry away;
  away.strand_count = 1;
  away.verts_per_strand = 2;
  away.radius = {1e-3f};
  away.color = {0.4f, 0.2f, 0.1f};
  away.position = {0.0f, 0.0f, 50.0f, 0.0f, 0.1f, 50.0f};  // behind the camera
  away.wetness = {0.0f, 0.0f};
  auto linear = [](uint8_t v) {
    const double c = v / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const StrandGeometry* none = nullptr;
  for (const StrandGeometry* strands : {none, static_cast<const StrandGeometry*>(&away)}) {
    RenderScene sc = SceneFor(s, strands, NamedView::kFront, 320, 240);
    sc.shadows = false;
    sc.background = Vec3::Zero();
    const Image black = Render(sc);
    sc.background = Vec3::Ones();
    const Image white = Render(sc);
    const int w = sc.width, h = sc.height;
    auto coverage = [&](int p) {  // 1 - (white - black), averaged over r, g, b
      double d = 0;
      for (int c = 0; c < 3; ++c)
        d += linear(white.rgba[p * 4 + c]) - linear(black.rgba[p * 4 + c]);
      return 1.0 - d / 3.0;
    };
    double ratio_sum = 0;
    int edges = 0;
    for (int y = 1; y + 1 < h; ++y)
      for (int x = 1; x + 1 < w; ++x) {
        const int p = y * w + x;
        const double a = coverage(p);
        if (a < 0.3 || a > 0.7) continue;  // partly covered pixels only
        for (int q : {p - 1, p + 1, p - w, p + w}) {
          if (coverage(q) < 0.99) continue;  // a covered neighbour
          const double own = linear(black.rgba[p * 4 + 1]) / a;
          const double next = linear(black.rgba[q * 4 + 1]);
          if (next < 0.05) continue;
          ratio_sum += own / next;
          ++edges;
          break;
        }
      }
    ASSERT_GT(edges, 20) << (strands ? "C++ composite" : "GL composite");
    // Measured: ~1.0 blended once, ~0.5 blended twice.
    EXPECT_NEAR(ratio_sum / edges, 1.0, 0.15) << (strands ? "C++ composite" : "GL composite");
  }
}

// Where the head's anti-aliased silhouette lies over hair, its pixels blend
// the body with the hair, not with the background: hiding the hair behind a
// partly covered pixel let the background through as a light rim. Behind
// the head an opaque sheet of strands; over a black and over a white
// background every pixel where the sheet alone is opaque must read the same.
TEST_F(RendererGLTest, HairBehindTheBodysSilhouetteHidesTheBackground) {
  StrandGeometry sheet;
  sheet.verts_per_strand = 9;
  for (int layer = 0; layer < 3; ++layer)
    for (int k = 0; k < 240; ++k) {  // along x, 0.5 mm apart, from y = 0.02 to 0.14 m
      ++sheet.strand_count;
      sheet.radius.push_back(1e-3f);
      sheet.color.insert(sheet.color.end(), {0.3f, 0.15f, 0.08f});
      for (int v = 0; v < sheet.verts_per_strand; ++v) {
        sheet.position.insert(sheet.position.end(),
                              {-0.14f + 0.035f * v, 0.02f + 0.0005f * k, -0.15f - 0.01f * layer});
        sheet.wetness.push_back(0.0f);
      }
    }
  const HairState s = MakeRestState(*model_);
  RenderScene sc = SceneFor(s, &sheet, NamedView::kFront, 320, 240);
  sc.shadows = false;
  auto render = [&](const Vec3& background, bool body) {
    RenderScene r = sc;
    r.background = background;
    if (!body) r.body = BodyMesh{};
    return Render(r);
  };
  const Image sheet_black = render(Vec3::Zero(), false), sheet_white = render(Vec3::Ones(), false);
  const Image black = render(Vec3::Zero(), true), white = render(Vec3::Ones(), true);
  const int w = sc.width, h = sc.height;
  auto differ = [&](const Image& a, const Image& b, int p) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.rgba[p * 4 + c] - b.rgba[p * 4 + c]));
    return d;
  };
  int checked = 0, worst = 0;
  for (int y = 2; y + 2 < h; ++y)
    for (int x = 2; x + 2 < w; ++x) {
      bool opaque = true;  // the sheet alone hides the background here and around
      for (int dy = -2; dy <= 2 && opaque; ++dy)
        for (int dx = -2; dx <= 2 && opaque; ++dx)
          opaque = differ(sheet_black, sheet_white, (y + dy) * w + x + dx) <= 2;
      if (!opaque) continue;
      ++checked;
      worst = std::max(worst, differ(black, white, y * w + x));
    }
  ASSERT_GT(checked, 2000);  // the sheet is there, and the head's edge crosses it
  EXPECT_LE(worst, 8);       // measured before the fix: ~150 on the silhouette
}

// The body's shadow from its own depth map, seen from the light, must not
// speckle the surfaces that face the light (shadow acne). The head alone
// (convex: it cannot shadow itself where it faces the light) and a strand
// far off to one side that stretches the light's view, so its texels are
// coarse (~5 mm): a fixed 2 mm offset along the normal left dark dashes
// where the light grazes (281 of ~16,700 head pixels); the offset follows
// the texel size (none).
TEST_F(RendererGLTest, TheBodyDoesNotShadowItselfInSpecks) {
  StrandGeometry far_off = StackedStrands(1);
  for (size_t k = 0; k < far_off.position.size(); k += 3) far_off.position[k + 2] -= 0.9f;
  const HairState s = MakeRestState(*model_);
  BodyDef head_only = model_->body;
  head_only.neck = head_only.shoulders = Capsule{Vec3(0, -5, 0), Vec3(0, -5.01, 0), 0.001};
  RenderScene sc = SceneFor(s, &far_off, NamedView::kFront, 320, 240);
  sc.body = MakeBodyMesh(head_only, s.head_pose);
  sc.camera = NamedCamera(NamedView::kFront, Vec3::Zero(), 0.5);
  const Image lit = Render(sc);
  sc.shadows = false;
  const Image unshadowed = Render(sc);
  int differing = 0, head = 0;
  for (size_t p = 0; p < lit.rgba.size() / 4; ++p) {
    if (lit.rgba[p * 4 + 2] > 230) continue;  // the background
    ++head;
    int d = 0;
    for (int c = 0; c < 3; ++c)
      d = std::max(d, std::abs(lit.rgba[p * 4 + c] - unshadowed.rgba[p * 4 + c]));
    differing += d > 8;
  }
  ASSERT_GT(head, 10000);
  EXPECT_LT(differing, head / 500) << differing << " of " << head << " head pixels";
}

TEST_F(RendererGLTest, WetHairIsDarkerWithANarrowerBrighterHighlight) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry dry;
  BuildStrandGeometry(*model_, s, 3, nullptr, &dry);
  StrandGeometry wet = dry;  // same geometry, only the wetness differs
  std::fill(wet.wetness.begin(), wet.wetness.end(), 1.0f);
  // Hair alone on a dark background, so only hair is measured.
  RenderScene base = SceneFor(s, nullptr, NamedView::kFront, 320, 240);
  base.body = BodyMesh{};
  base.background = Vec3(0.02, 0.02, 0.02);
  RenderScene sd = base, sw = base;
  sd.strands = &dry;
  sw.strands = &wet;
  const Image bare = Render(base), d = Render(sd), w = Render(sw);
  const std::vector<char> mask = HairMask(d, bare);
  double ld = 0, lw = 0, maxd = 0, maxw = 0;
  size_t n = 0;
  for (size_t p = 0; p < mask.size(); ++p)
    if (mask[p]) {
      ld += Luma(d, p), lw += Luma(w, p), ++n;
      maxd = std::max(maxd, Luma(d, p));
      maxw = std::max(maxw, Luma(w, p));
    }
  ASSERT_GT(n, 1000u);
  EXPECT_LT(lw / n, 0.9 * ld / n);  // darker
  EXPECT_GT(maxw, maxd);            // brighter highlight
  // Narrower: fewer hair pixels lie near the image's own highlight.
  size_t hd = 0, hw = 0;
  for (size_t p = 0; p < mask.size(); ++p)
    if (mask[p]) hd += Luma(d, p) > 0.8 * maxd, hw += Luma(w, p) > 0.8 * maxw;
  EXPECT_LT(hw, hd);
}

TEST_F(RendererGLTest, AHalfWetGroomDiffersOnlyOnTheWetHalf) {
  HairState dry = MakeRestState(*model_), half = dry;
  ASSERT_TRUE(ApplyWater(*model_, Region::Section(ScalpSection::kLeft), 1.0, &half, nullptr).ok());
  StrandGeometry gd, gh;
  BuildStrandGeometry(*model_, dry, 3, nullptr, &gd);
  BuildStrandGeometry(*model_, dry, 3, nullptr, &gh);
  // Same positions; the wetness of the wet section's strands only.
  StrandGeometry wet_geom;
  BuildStrandGeometry(*model_, half, 3, nullptr, &wet_geom);
  gh.wetness = wet_geom.wetness;
  const RenderScene base = SceneFor(dry, nullptr, NamedView::kFront, 320, 240);
  RenderScene sd = base, sh = base;
  sd.strands = &gd;
  sh.strands = &gh;
  const Image d = Render(sd), h = Render(sh);
  // The person's left (+x) is on the image's right in the front view.
  double diff_left_img = 0, diff_right_img = 0;
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      const size_t p = static_cast<size_t>(y) * d.width + x;
      const double diff = std::abs(Luma(d, p) - Luma(h, p));
      (x < d.width * 0.4 ? diff_left_img : diff_right_img) +=
          (x < d.width * 0.4 || x > d.width * 0.6) ? diff : 0;
    }
  EXPECT_GT(diff_right_img, 20 * (diff_left_img + 1));
}

TEST_F(RendererGLTest, ShadowsDarkenTheHair) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 3, nullptr, &g);
  RenderScene on = SceneFor(s, &g, NamedView::kBack), off = on, bare = on;
  off.shadows = false;
  bare.strands = nullptr;
  const Image a = Render(on), b = Render(off), c = Render(bare);
  const std::vector<char> mask = HairMask(b, c);
  double la = 0, lb = 0;
  for (size_t p = 0; p < mask.size(); ++p)
    if (mask[p]) la += Luma(a, p), lb += Luma(b, p);
  EXPECT_LT(la, 0.9 * lb);
}

// Hue (degrees) and saturation (HSV) of an sRGB pixel.
struct HueSat {
  double hue = 0, sat = 0;
};
HueSat HueSatOf(const Image& im, size_t p) {
  const double r = im.rgba[p * 4], g = im.rgba[p * 4 + 1], b = im.rgba[p * 4 + 2];
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b}), c = hi - lo;
  HueSat out;
  if (c <= 0.0) return out;
  out.sat = c / hi;
  if (hi == r)
    out.hue = 60.0 * std::fmod((g - b) / c + 6.0, 6.0);
  else if (hi == g)
    out.hue = 60.0 * ((b - r) / c + 2.0);
  else
    out.hue = 60.0 * ((r - g) / c + 4.0);
  return out;
}

// Seen from the back, the hair lies in the shadow of the head and of the
// hair nearer the light. Where the shadow darkens hair by a third or more,
// that hair keeps its hue within 10 degrees and its saturation (mean over
// the pixels, at least 95% of the lit one's): shadowed red hair reads as
// deep red, not as grey over the background.
TEST_F(RendererGLTest, HairInShadowKeepsItsHueAndDarkens) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 3, nullptr, &g);
  RenderScene on = SceneFor(s, &g, NamedView::kBack, 320, 240), off = on, bare = on;
  off.shadows = false;
  bare.strands = nullptr;
  const Image a = Render(on), b = Render(off), c = Render(bare);
  int count = 0;
  double hue_off = 0, sat_on = 0, sat_off = 0;
  for (size_t p = 0; p < a.rgba.size() / 4; ++p) {
    const bool covered = std::abs(Luma(b, p) - Luma(c, p)) > 30;
    if (!covered || Luma(a, p) > 0.67 * Luma(b, p)) continue;
    const HueSat x = HueSatOf(a, p), y = HueSatOf(b, p);
    double d = std::abs(x.hue - y.hue);
    hue_off += std::min(d, 360.0 - d);
    sat_on += x.sat;
    sat_off += y.sat;
    ++count;
  }
  ASSERT_GT(count, 200) << "too few shadowed hair pixels to judge";
  EXPECT_LT(hue_off / count, 10.0);
  EXPECT_GT(sat_on, 0.95 * sat_off) << "shadowed hair turns grey";
}

// Figure 5's hair, dry and at rest, over the shoulders: where it lies on
// the body the body hardly shows through.
TEST_F(RendererGLTest, DenseDryHairHidesTheBodyBehindIt) {
  std::vector<double> shows =
      BodyShowsThrough(test::MakePresetModel("figure5"), Figure5Camera(), 320, 240, true).share;
  ASSERT_GT(shows.size(), 500u) << "too little hair over the body to judge";
  std::sort(shows.begin(), shows.end());
  EXPECT_LT(shows[shows.size() / 2], 0.15) << "median share of the body that shows";
  EXPECT_LT(shows[shows.size() * 3 / 4], 0.4) << "upper quartile";
}

// Interpolated children fill the scalp between wisps: in a close-up of the
// crown from behind (strands over a pixel wide, so the level of detail
// draws children), less of the head shows through figure 5's hair with
// its children than without them (0.18% against 2.8%).
TEST_F(RendererGLTest, ChildrenCoverTheScalpInACloseUp) {
  GroomDef groom;
  ASSERT_TRUE(GroomPreset("figure5", 1, &groom).ok());
  GroomDef bare = groom;
  bare.children_per_wisp = 0;
  auto shows = [&](const GroomDef& def) {
    const ShowThrough st =
        BodyShowsThrough(test::MakeModel(def),
                         NamedCamera(NamedView::kBack, Vec3(0, 0.06, 0), 0.35), 640, 480, false);
    EXPECT_EQ(st.strand_stride, 1);
    EXPECT_GT(st.share.size(), 3000u) << "too little of the head in the picture to judge";
    double sum = 0;
    for (double x : st.share) sum += x;
    return sum / std::max<size_t>(st.share.size(), 1);
  };
  const double with = shows(groom), without = shows(bare);
  // The service builds children only for such a view (MayDrawChildren):
  // not for figure 5's own at 640x480, where strands are ~0.35 px wide.
  const HairModel m = test::MakeModel(groom);
  const HairState s = MakeRestState(m);
  const float r = static_cast<float>(m.material.strand_radius);
  RenderScene sc;
  sc.camera = NamedCamera(NamedView::kBack, Vec3(0, 0.06, 0), 0.35);
  EXPECT_TRUE(MayDrawChildren(sc, r, s.local));
  sc.camera = Figure5Camera();
  EXPECT_FALSE(MayDrawChildren(sc, r, s.local));
  sc.max_strand_stride = 1;
  EXPECT_TRUE(MayDrawChildren(sc, r, s.local));
  EXPECT_LT(with, 0.5 * without) << "mean share of the head that shows: " << with << " with, "
                                 << without << " without children";
}

// Gaps between hair along the picture's rows: runs of pixels without hair
// that have hair on both sides.
struct Gaps {
  int count = 0;
  double mean_width = 0;  // pixels
};
Gaps GapsOf(const std::vector<char>& hair, int width, int height) {
  Gaps out;
  long total = 0;
  for (int y = 0; y < height; ++y) {
    int last_hair = -1;
    for (int x = 0; x < width; ++x) {
      if (!hair[static_cast<size_t>(y) * width + x]) continue;
      if (last_hair >= 0 && x - last_hair > 1) ++out.count, total += x - last_hair - 1;
      last_hair = x;
    }
  }
  out.mean_width = out.count > 0 ? static_cast<double>(total) / out.count : 0.0;
  return out;
}

// Fixative gathers bonded wisps into bundles: in a picture large enough to
// resolve the strands (1280x960), treated hair shows no more gaps between
// strands than untreated hair, and wider ones (here 6% fewer, 1.66x as
// wide: the strands of a bundle close up, the bundles stand apart).
TEST_F(RendererGLTest, FixativeDrawsHairInBundlesWithFewerWiderGaps) {
  const HairState dry = MakeRestState(*model_);
  HairState fixed = dry;
  StepWorkspace ws(1);
  ASSERT_TRUE(ApplyFixative(*model_, Region::All(), 1.0, 1.0, &fixed, &ws, nullptr).ok());
  ASSERT_GT(fixed.bonds.size(), 0u);
  StrandGeometry gd, gf;
  BuildStrandGeometry(*model_, dry, 3, nullptr, &gd);
  BuildStrandGeometry(*model_, fixed, 3, nullptr, &gf);
  RenderScene sd = SceneFor(dry, &gd, NamedView::kBack, 1280, 960), sf = sd, bare = sd;
  sf.strands = &gf;
  bare.strands = nullptr;
  const Image a = Render(sd), b = Render(sf), c = Render(bare);
  const Gaps d = GapsOf(HairMask(a, c), a.width, a.height);
  const Gaps f = GapsOf(HairMask(b, c), b.width, b.height);
  EXPECT_LE(f.count, d.count) << "dry " << d.count << ", fixative " << f.count;
  EXPECT_GT(f.mean_width, 1.4 * d.mean_width)
      << "dry " << d.mean_width << " px, fixative " << f.mean_width << " px";
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The largest channel difference between two images of one size, and the
// fraction of pixels with a channel off by more than `tolerance`.
struct ImageDiff {
  int max = 0;
  double fraction_over = 0;
};
ImageDiff Compare(const Image& a, const Image& b, int tolerance) {
  ImageDiff out;
  size_t over = 0;
  const size_t n = a.rgba.size() / 4;
  for (size_t p = 0; p < n; ++p) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.rgba[p * 4 + c] - b.rgba[p * 4 + c]));
    out.max = std::max(out.max, d);
    over += d > tolerance;
  }
  out.fraction_over = n > 0 ? static_cast<double>(over) / n : 0.0;
  return out;
}

TEST_F(RendererGLTest, GoldenImageOfASmallSceneAndDeterministicRunToRun) {
  StrandGeometry g;
  const RenderScene sc = WetBackScene(&g, 160, 120);
  const Image a = Render(sc), b = Render(sc);
  EXPECT_EQ(a.rgba, b.rgba);  // bit-identical run to run
  const std::string path = std::string(HAIRSIM_TEST_DATA) + "/golden_small.png";
  if (std::getenv("HAIRSIM_UPDATE_GOLDEN") != nullptr) {
    std::string png;
    ASSERT_TRUE(EncodePng(a, 9, &png).ok());
    std::ofstream(path, std::ios::binary) << png;
  }
  Image golden;
  const Status st = DecodePng(ReadFile(path), &golden);
  ASSERT_TRUE(st.ok()) << path << ": " << st.message() << " (HAIRSIM_UPDATE_GOLDEN=1 writes it)";
  ASSERT_EQ(golden.width, a.width);
  ASSERT_EQ(golden.height, a.height);
  // Thresholds: no channel off by more than 24 levels, and at most 0.5% of
  // pixels off by more than 4 (room for another GL driver's rounding).
  const ImageDiff d = Compare(golden, a, 4);
  EXPECT_LE(d.max, 24);
  EXPECT_LE(d.fraction_over, 0.005);
}

// A frame over 2560x1600 gives its buffers back afterwards; the frames
// after it, large or small, are drawn as on a fresh renderer.
TEST_F(RendererGLTest, FramesAfterALargeOneAreUnchanged) {
  StrandGeometry g;
  const RenderScene small = WetBackScene(&g, 160, 120);
  RenderScene large = small;
  large.width = 2600;
  large.height = 1700;
  const Image s1 = Render(small), l1 = Render(large), s2 = Render(small), l2 = Render(large);
  EXPECT_EQ(s1.rgba, s2.rgba);
  EXPECT_EQ(l1.rgba, l2.rgba);
  EXPECT_EQ(l1.width, 2600);
}

// Renders `scenes` in turn with one renderer of its own context, made
// with `options`, keeping each frame's timings.
std::vector<Image> RenderInTurn(const std::vector<RenderScene>& scenes,
                                const GlRendererOptions& options,
                                std::vector<RenderTimings>* timings) {
  std::unique_ptr<EglContext> ctx;
  std::vector<Image> images(scenes.size());
  timings->assign(scenes.size(), RenderTimings{});
  EXPECT_TRUE(EglContext::Create("auto", &ctx).ok());
  if (!ctx || !ctx->MakeCurrent().ok()) return images;
  {
    std::unique_ptr<GlRenderer> r;
    const Status created = GlRenderer::Create(&r, options);
    EXPECT_TRUE(created.ok()) << created.message();
    if (created.ok()) {
      EXPECT_EQ(r->strand_path(), options.strands);
    }
    for (size_t k = 0; r && k < scenes.size(); ++k) {
      const Status s = r->Render(scenes[k], &images[k], &(*timings)[k]);
      EXPECT_TRUE(s.ok()) << s.message();
    }
  }
  ctx->Release();
  return images;
}

// Renders `sc` with its own context and a renderer made with `options`.
Image RenderWith(const RenderScene& sc, const GlRendererOptions& options) {
  std::vector<RenderTimings> t;
  return RenderInTurn({sc}, options, &t)[0];
}

// A renderer keeps the body of its last frame while the camera, frame
// size, light and body stay: the hair moving over it (its shadow on the
// skin with it) must give the frame a fresh renderer draws, and a change
// of any of them must draw the body again.
TEST_F(RendererGLTest, AStillBodyIsDrawnOnceAndTheFrameIsTheSame) {
  StrandGeometry g1;
  const RenderScene first = WetBackScene(&g1, 240, 180);
  StrandGeometry g2 = g1;  // the hair 1 cm to the side and 5 mm down
  for (size_t i = 0; i < g2.position.size(); i += 3) g2.position[i] += 0.01f;
  for (size_t i = 1; i < g2.position.size(); i += 3) g2.position[i] -= 0.005f;
  RenderScene moved = first;
  moved.strands = &g2;
  RenderScene turned = moved;  // another camera
  turned.camera = NamedCamera(NamedView::kLeft, Vec3(0, -0.05, 0), 0.9);
  RenderScene lit = moved;  // another light
  lit.light.direction = Vec3(-0.4, 0.8, 0.6);
  RenderScene posed = moved;  // the head turned
  HeadPose pose;
  pose.rotation = Quat(Eigen::AngleAxisd(0.2, Vec3::UnitY()));
  posed.body = MakeBodyMesh(model_->body, pose);
  for (StrandPath path : {StrandPath::kCpu, StrandPath::kCompute}) {
    std::vector<RenderTimings> t;
    const std::vector<Image> run =
        RenderInTurn({first, moved, turned, moved, lit, posed, posed}, {path, 2}, &t);
    const std::vector<bool> drawn = {true, false, true, true, true, true, false};
    for (size_t k = 0; k < drawn.size(); ++k) EXPECT_EQ(t[k].body_drawn, drawn[k]) << k;
    std::vector<RenderTimings> fresh_t;
    const std::vector<Image> fresh = RenderInTurn({moved}, {path, 2}, &fresh_t);
    EXPECT_EQ(run[1].rgba, fresh[0].rgba);  // the kept body, the hair moved
    EXPECT_EQ(run[3].rgba, fresh[0].rgba);  // after another camera
    EXPECT_NE(run[0].rgba, run[1].rgba);    // the hair did move
    const std::vector<Image> fresh_posed = RenderInTurn({posed}, {path, 2}, &fresh_t);
    EXPECT_EQ(run[6].rgba, fresh_posed[0].rgba);
  }
}

// Geometry built only for the strands the level of detail may draw
// (WispStrides) draws the frame of the whole geometry from fewer strands.
// Not byte for byte: a strand not built has no width, so where one would
// have been the widest of its group, the level of detail may group more
// (it decides at a pixel's width, where either way draws the same
// coverage and tone, as StrandLevelOfDetailKeepsCoverageAndTone holds).
TEST_F(RendererGLTest, GeometryForTheDrawnStrandsOnlyDrawsTheSameFrame) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry all, some;
  BuildStrandGeometry(*model_, s, 3, nullptr, &all);
  RenderScene whole = SceneFor(s, &all, NamedView::kThreeQuarter, 320, 240);
  for (const double distance : {0.9, 0.3}) {
    whole.camera = NamedCamera(NamedView::kThreeQuarter, Vec3(0, -0.05, 0), distance);
    std::vector<int> stride;
    const float radius = static_cast<float>(model_->material.strand_radius);
    WispStrides(whole, radius, s.local, model_->nnode, model_->nstrand, &stride);
    BuildStrandGeometry(*model_, s, 3, nullptr, &some, true, &stride);
    RenderScene part = whole;
    part.strands = &some;
    size_t built = 0;
    for (float r : some.radius) built += r > 0.0f;
    RenderTimings ta, tp;
    Image a, b;
    ASSERT_TRUE(pool_->Render(whole, &a, &ta).ok());
    ASSERT_TRUE(pool_->Render(part, &b, &tp).ok());
    if (distance < 0.5) {  // a close-up draws every strand: the same bytes
      EXPECT_EQ(built, all.radius.size());
      EXPECT_EQ(a.rgba, b.rgba);
      continue;
    }
    EXPECT_LE(built, all.radius.size() / 2);  // far: every second strand or fewer
    EXPECT_GE(ta.strand_stride, 2);
    const Image bare_far = Render([&] {
      RenderScene sc = whole;
      sc.strands = nullptr;
      return sc;
    }());
    ExpectSameCoverageAndTone(a, b, bare_far);
  }
}

// Two sessions' frames in turn on the pool's two contexts: each goes back
// to the context that kept its body, so after the first frame of each
// neither draws its body again.
TEST_F(RendererGLTest, APoolSendsAFrameToTheContextThatKeepsItsBody) {
  ASSERT_GE(pool_->size(), 2);
  StrandGeometry g;
  const RenderScene a = WetBackScene(&g, 160, 120);
  RenderScene b = a;
  b.camera = NamedCamera(NamedView::kLeft, Vec3(0, -0.05, 0), 0.9);
  // Two more first, so neither context keeps a body of an earlier test.
  RenderScene c = a, d = a;
  c.camera = NamedCamera(NamedView::kFront, Vec3(0, -0.05, 0), 0.9);
  d.camera = NamedCamera(NamedView::kBack, Vec3(0, -0.05, 0), 0.9);
  Image img;
  RenderTimings t;
  ASSERT_TRUE(pool_->Render(c, &img, &t).ok());
  ASSERT_TRUE(pool_->Render(d, &img, &t).ok());
  std::vector<bool> drawn;
  for (const RenderScene* sc : std::vector<const RenderScene*>{&a, &b, &a, &b, &a, &b}) {
    ASSERT_TRUE(pool_->Render(*sc, &img, &t).ok());
    drawn.push_back(t.body_drawn);
  }
  EXPECT_EQ(drawn, (std::vector<bool>{true, true, false, false, false, false}));
}

// The strand level of detail (RenderScene::max_strand_stride): groups of k
// strands all drawn under 1/k of a pixel wide are drawn as one strand k
// times as wide. The hair must cover as much and keep its tone, and a
// close-up, where strands are wider, must be drawn strand for strand.
TEST_F(RendererGLTest, StrandLevelOfDetailKeepsCoverageAndTone) {
  auto drawn_radius = [](std::vector<float> width, int per_wisp, int max_stride, int* largest) {
    std::vector<float> drawn;
    *largest = StrandLevelOfDetail(std::vector<float>(width.size(), 1.0f), width, per_wisp, 0,
                                   max_stride, &drawn);
    return drawn;
  };
  using V = std::vector<float>;
  int k = 0;
  EXPECT_EQ(drawn_radius(V(8, 0.35f), 8, 4, &k), (V{2, 0, 2, 0, 2, 0, 2, 0}));
  EXPECT_EQ(k, 2);
  EXPECT_EQ(drawn_radius(V(8, 0.2f), 8, 4, &k), (V{4, 0, 0, 0, 4, 0, 0, 0}));
  EXPECT_EQ(k, 4);
  EXPECT_EQ(drawn_radius(V(8, 0.6f), 8, 4, &k), V(8, 1.0f));
  EXPECT_EQ(k, 1);
  EXPECT_EQ(drawn_radius(V(8, 0.1f), 8, 1, &k), V(8, 1.0f));
  // A wide strand keeps its pair apart; groups stay within a wisp (of 5
  // here); wisps of one strand are drawn as they are.
  EXPECT_EQ(drawn_radius(V{0.2f, 0.2f, 0.2f, 0.9f, 0.2f, 0.2f, 0.2f, 0.2f}, 8, 4, &k),
            (V{2, 0, 1, 1, 4, 0, 0, 0}));
  EXPECT_EQ(drawn_radius(V(10, 0.1f), 5, 4, &k), (V{4, 0, 0, 0, 1, 4, 0, 0, 0, 1}));
  EXPECT_EQ(drawn_radius(V(4, 0.1f), 1, 4, &k), V(4, 1.0f));
  EXPECT_EQ(k, 1);
  // Wisps of 4 strands and 4 children: children only where the wisp's own
  // strands are a pixel wide or more, or every strand is asked for.
  auto with_children = [](std::vector<float> width, int max_stride) {
    std::vector<float> drawn;
    StrandLevelOfDetail(std::vector<float>(width.size(), 1.0f), width, 8, 4, max_stride, &drawn);
    return drawn;
  };
  EXPECT_EQ(with_children(V(8, 0.35f), 4), (V{2, 0, 2, 0, 0, 0, 0, 0}));
  EXPECT_EQ(with_children(V(8, 0.7f), 4), (V{1, 1, 1, 1, 0, 0, 0, 0}));
  EXPECT_EQ(with_children(V(8, 1.2f), 4), V(8, 1.0f));
  EXPECT_EQ(with_children(V(8, 0.35f), 1), V(8, 1.0f));
  EXPECT_EQ(with_children(V{1.2f, 1.2f, 1.2f, 0.9f, 1, 1, 1, 1}, 4), (V{1, 1, 1, 1, 0, 0, 0, 0}));
  // The opacity map's: drawn strands paired within a wisp, each pair's
  // width on one (the opacity it splats), an odd one out as it is.
  auto light = [](std::vector<float> drawn, int per_wisp) {
    std::vector<float> out;
    LightLevelOfDetail(drawn, per_wisp, &out);
    return out;
  };
  EXPECT_EQ(light(V{2, 0, 2, 0, 2, 0, 2, 0}, 8), (V{4, 0, 0, 0, 4, 0, 0, 0}));
  EXPECT_EQ(light(V{1, 2, 3, 1, 1, 0}, 3), (V{3, 0, 3, 2, 0, 0}));
  EXPECT_EQ(light(V{1, 1, 1, 1}, 1), V(4, 1.0f));
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 3, nullptr, &g);
  RenderScene sc = SceneFor(s, &g, NamedView::kThreeQuarter, 320, 240);
  RenderScene every = sc;
  every.max_strand_stride = 1;
  Image lod, all, bare;
  RenderTimings t;
  ASSERT_TRUE(pool_->Render(sc, &lod, &t).ok());
  EXPECT_GE(t.strand_stride, 2);
  ASSERT_TRUE(pool_->Render(every, &all, &t).ok());
  EXPECT_EQ(t.strand_stride, 1);
  bare = Render(SceneFor(s, nullptr, NamedView::kThreeQuarter, 320, 240));
  ExpectSameCoverageAndTone(all, lod, bare);
  // Close up the strands are wider than half a pixel: every one is drawn.
  RenderScene near = SceneFor(s, &g, NamedView::kThreeQuarter, 640, 480);
  near.camera = NamedCamera(NamedView::kThreeQuarter, Vec3(0, -0.05, 0), 0.2);
  RenderScene near_every = near;
  near_every.max_strand_stride = 1;
  Image a, b;
  ASSERT_TRUE(pool_->Render(near, &a, &t).ok());
  EXPECT_EQ(t.strand_stride, 1);
  ASSERT_TRUE(pool_->Render(near_every, &b, nullptr).ok());
  EXPECT_EQ(a.rgba, b.rgba);
}

// The C++ strand passes (chosen on llvmpipe) and the compute shaders walk
// the same pixels with the same sums: the images differ only by float
// rounding, and the C++ image does not depend on its thread count.
TEST_F(RendererGLTest, CpuAndComputeStrandPathsDrawTheSameImage) {
  StrandGeometry g;
  const RenderScene whole = WetBackScene(&g, 240, 180);
  // A close-up too: strands several pixels wide with round caps, hair
  // behind the head and running off the image.
  RenderScene close = whole;
  close.camera = NamedCamera(NamedView::kThreeQuarter, Vec3(0.0, -0.02, 0.0), 0.3);
  // And with no background: alpha the coverage, in both composites.
  RenderScene clear = whole;
  clear.transparent = true;
  for (const RenderScene& sc : {whole, close, clear}) {
    RenderScene bare = sc;
    bare.strands = nullptr;
    const Image gpu = RenderWith(sc, {StrandPath::kCompute, 0});
    const Image cpu1 = RenderWith(sc, {StrandPath::kCpu, 1});
    const Image cpu3 = RenderWith(sc, {StrandPath::kCpu, 3});
    const Image background = RenderWith(bare, {StrandPath::kCpu, 1});
    ASSERT_EQ(gpu.rgba.size(), cpu1.rgba.size());
    EXPECT_EQ(cpu1.rgba, cpu3.rgba);
    EXPECT_GT(Fraction(HairMask(cpu1, background)), 0.1);  // the hair is there
    const ImageDiff d = Compare(gpu, cpu1, 2);
    EXPECT_LE(d.fraction_over, 0.002);
    // Rounding may flip which walk draws a segment about a pixel wide
    // (thin or wide), or which of two segments takes a joint's pixel: a
    // handful of pixels (llvmpipe: 3 of 43,200 in the close-up, by 10-13).
    const ImageDiff far = Compare(gpu, cpu1, 8);
    EXPECT_LE(far.fraction_over * gpu.width * gpu.height, 10.0);
    EXPECT_LE(d.max, 24);
    if (sc.transparent) {
      for (const Image* img : {&gpu, &cpu1, &background}) EXPECT_EQ(img->rgba[3], 0);  // a corner
    }
  }
}

TEST_F(RendererGLTest, ManyRendersFromSeveralThreadsWithoutErrors) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 2, nullptr, &g);
  ExpectTheSameFramesFromFourThreads({SceneFor(s, &g, NamedView::kFront, 96, 72)}, 8);
}

// Both contexts drawing at once, each at a new size and view on every
// frame (the targets re-created, the body redrawn, every read-back): the
// server's load test's pattern.
TEST_F(RendererGLTest, FramesOfChangingSizesOnBothContextsAtOnce) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 2, nullptr, &g);
  ExpectTheSameFramesFromFourThreads(
      {SceneFor(s, &g, NamedView::kFront, 96, 72), SceneFor(s, &g, NamedView::kLeft, 48, 36),
       SceneFor(s, &g, NamedView::kBack, 64, 48)},
      60);
}

// While a 4096x4096 frame renders, another frame over 2560x1600 must wait
// for it (here: refused at once, with no wait), and a small one need not.
// A large frame that does wait lets its caller go as soon as the caller is
// cancelled, not after its 30 s wait (or the frame ahead of it).
TEST_F(RendererGLTest, ALargeFrameInFlightHoldsOffOtherLargeOnesOnly) {
  const HairState s = MakeRestState(*model_);
  StrandGeometry g;
  BuildStrandGeometry(*model_, s, 2, nullptr, &g);
  const RenderScene huge = SceneFor(s, &g, NamedView::kFront, 4096, 4096);
  const RenderScene large = SceneFor(s, &g, NamedView::kFront, 3000, 3000);
  const RenderScene small = SceneFor(s, &g, NamedView::kFront, 64, 48);
  Status huge_status;
  std::thread first([&] {
    Image img;
    huge_status = pool_->Render(huge, &img, nullptr);
  });
  while (pool_->pixels_in_flight() == 0) std::this_thread::yield();
  Image img;
  const Status refused = pool_->Render(large, &img, nullptr, std::chrono::milliseconds(0));
  const Status beside = pool_->Render(small, &img, nullptr, std::chrono::milliseconds(0));
  std::atomic<bool> gone{false};
  std::atomic<int> polls{0};
  Status waiting;
  std::thread second([&] {
    Image big;
    waiting = pool_->Render(large, &big, nullptr, std::chrono::seconds(30), [&] {
      ++polls;
      return gone.load();
    });
  });
  while (polls.load() < 2) std::this_thread::yield();  // it is waiting, and polling
  gone = true;
  second.join();
  const bool still_rendering = pool_->pixels_in_flight() >= 4096u * 4096u;
  first.join();
  ASSERT_TRUE(still_rendering) << "the 4096x4096 frame ended before the checks";
  EXPECT_EQ(refused.code(), StatusCode::kResourceExhausted) << refused.message();
  EXPECT_TRUE(beside.ok()) << beside.message();
  EXPECT_EQ(waiting.code(), StatusCode::kCancelled) << waiting.message();
  EXPECT_NE(waiting.message().find("cancelled"), std::string::npos);
  EXPECT_TRUE(huge_status.ok()) << huge_status.message();
  EXPECT_EQ(pool_->pixels_in_flight(), 0u);
}

TEST_F(RendererGLTest, BadScenesAndPlatformsAreReportedNotAborted) {
  RenderScene sc;
  sc.width = 5000;
  Image img;
  Status s = pool_->Render(sc, &img, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("width"), std::string::npos);
  sc.width = 64;
  sc.camera.fov_y = NAN;
  EXPECT_NE(pool_->Render(sc, &img, nullptr).message().find("fov"), std::string::npos);
  sc.camera.fov_y = 0.8;
  sc.max_strand_stride = 0;
  s = pool_->Render(sc, &img, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("max_strand_stride"), std::string::npos);
  std::unique_ptr<EglContext> ctx;
  EXPECT_EQ(EglContext::Create("vulkan", &ctx).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace hairsim
