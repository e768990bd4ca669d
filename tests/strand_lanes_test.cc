// The renderer's AVX2 lanes give the bits of the one-at-a-time code they
// stand for: the thin strand walk eight lines at a time (strand_walk8.h)
// every fragment of the one-line walk (strand_walk.h), the same indices,
// t, depth and coverage, for lines at every angle and length, crossing
// the view's edges, and lanes left empty; the shadow at a strand's
// segments eight at a time (SegmentShadows) SegmentShadow's, inside and
// outside both shadow maps; the shading pass with lanes the same sums
// per pixel as without, and the opacity map the same words. No GL. Label:
// unit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <tuple>
#include <vector>

#include "hairsim/sim/geometry.h"
#include "renderer/src/camera_math.h"
#include "renderer/src/strand_lighting.h"
#include "renderer/src/strand_raster.h"
#include "renderer/src/strand_walk.h"
#include "renderer/src/strand_walk8.h"

namespace hairsim {
namespace {

// A fragment as its bits: index, then t, depth and coverage as uint32.
using Fragment = std::tuple<size_t, uint32_t, uint32_t, uint32_t>;

uint32_t Bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

#if HAIRSIM_THIN_LANES
// Random thin segments over a 64 x 48 view: most within it, some reaching
// past its edges, some a fraction of a pixel long.
std::vector<ThinLine> RandomLines(int count, const PixelRect& clip, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-8.0f, 72.0f), y(-8.0f, 56.0f), len(0.05f, 12.0f);
  std::uniform_real_distribution<float> angle(0.0f, 6.2831853f), z(-1.0f, 1.0f), cov(0.05f, 1.0f);
  std::vector<ThinLine> lines;
  while (static_cast<int>(lines.size()) < count) {
    const float ax = x(rng), ay = y(rng), l = len(rng), th = angle(rng);
    const ViewVertex a{ax, ay, z(rng), 1.0f, true};
    const ViewVertex b{ax + l * std::cos(th), ay + l * std::sin(th), z(rng), 1.0f, true};
    ThinLine line;
    if (SetUpThin(a, b, cov(rng), clip, &line)) lines.push_back(line);
  }
  return lines;
}

std::vector<Fragment> OneAtATime(const std::vector<ThinLine>& lines) {
  std::vector<Fragment> out;
  for (const ThinLine& l : lines)
    WalkThin(l, [&](size_t idx, float t, float d01, float cov) {
      out.emplace_back(idx, Bits(t), Bits(d01), Bits(cov));
    });
  return out;
}

std::vector<Fragment> EightAtATime(const std::vector<ThinLine>& lines) {
  std::vector<Fragment> out;
  ThinLanes lanes;
  auto walk = [&] {
    lanes.Pad();
    WalkThin8(lanes, [&](const ThinStep& s) {
      alignas(32) int32_t idx[8];
      alignas(32) float t[8], d01[8], cov[8], ok[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(idx), s.index);
      _mm256_store_ps(t, s.t);
      _mm256_store_ps(d01, s.depth01);
      _mm256_store_ps(cov, s.coverage);
      _mm256_store_ps(ok, s.ok);
      for (int i = 0; i < 8; ++i)
        if (Bits(ok[i]) != 0)
          out.emplace_back(static_cast<size_t>(idx[i]), Bits(t[i]), Bits(d01[i]), Bits(cov[i]));
    });
    lanes.count = 0;
  };
  for (const ThinLine& l : lines) {
    lanes.Add(l);
    if (lanes.count == ThinLanes::kLanes) walk();
  }
  if (lanes.count > 0) walk();  // the last lanes left partly empty
  return out;
}

TEST(StrandLanesTest, EightLinesAtATimeGiveTheFragmentsOfOneAtATime) {
  const PixelRect clip{0, 0, 63, 47};
  for (uint32_t seed : {1u, 2u, 3u}) {
    // 1003 lines: the last group holds three.
    const std::vector<ThinLine> lines = RandomLines(1003, clip, seed);
    std::vector<Fragment> one = OneAtATime(lines), eight = EightAtATime(lines);
    ASSERT_GT(one.size(), 5000u);  // a walk that drew nothing would pass below
    std::sort(one.begin(), one.end());
    std::sort(eight.begin(), eight.end());
    EXPECT_EQ(one, eight) << "seed " << seed;
    for (const auto& [idx, t, d01, cov] : one) ASSERT_LT(idx, 64u * 48u);
  }
}
#else
TEST(StrandLanesTest, EightLinesAtATimeGiveTheFragmentsOfOneAtATime) {
  GTEST_SKIP() << "built without AVX2: the renderer walks one line at a time";
}
#endif

TEST(StrandLanesTest, SegmentShadowsEightAtATimeGiveSegmentShadowsBits) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> word(0, 1024);  // alpha * 1024 a slice
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), wide(-0.3f, 1.3f);
  StrandShadow sh;
  sh.enabled = true;
  sh.size = 16, sh.slices = 4, sh.body_size = 8;
  std::vector<uint32_t> opacity(16 * 16 * 4);
  for (size_t t = 0; t < opacity.size(); t += 4)  // a prefix sum along each texel's slices
    for (uint32_t k = 0, sum = 0; k < 4; ++k) opacity[t + k] = sum += word(rng);
  std::vector<float> body(8 * 8);
  for (float& d : body) d = unit(rng);
  sh.opacity = opacity.data();
  sh.body_depth = body.data();
  const int n = 1003;  // 125 groups of eight and a tail of three
  std::vector<float> p[6];
  for (auto& v : p)
    for (int i = 0; i < n; ++i) v.push_back(wide(rng));
  // Points off both maps, on their edges, and not a number.
  p[0][3] = p[3][3] = -1e30f, p[0][5] = p[3][5] = 1.0f, p[1][9] = p[4][9] = 0.0f;
  p[0][11] = p[4][11] = std::nanf("");
  std::vector<float> out(n);
  SegmentShadows(sh, n, p[0].data(), p[1].data(), p[2].data(), p[3].data(), p[4].data(),
                 p[5].data(), out.data());
  int shadowed = 0, unlit = 0;
  for (int i = 0; i < n; ++i) {
    const float want = SegmentShadow(sh, p[0][i], p[1][i], p[2][i], p[3][i], p[4][i], p[5][i]);
    ASSERT_EQ(Bits(want), Bits(out[i])) << "point " << i << ": " << want << " against " << out[i];
    shadowed += want > 0.0f && want < 1.0f;
    unlit += want == 0.0f;
  }
  // Both maps took part: partial transmittance and the body's shadow.
  EXPECT_GT(shadowed, 100);
  EXPECT_GT(unlit, 50);
}

// Wavy strands about the origin, seen from 1 m: most drawn under a pixel
// wide (the thin walk, in lanes or not), every eighth wider (the span
// walk), some wet, some crossing the view's edge; a disc of body at the
// hair's depth hides part of them.
// Wavy strands hanging across a view around the origin, a third of them
// wet towards their tips; one in eight ~8x as wide as the others.
StrandGeometry WavyStrands(int strands, int verts, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  StrandGeometry g;
  g.strand_count = strands;
  g.verts_per_strand = verts;
  for (int s = 0; s < strands; ++s) {
    const float x0 = 0.3f * u(rng), y0 = 0.25f * u(rng), z0 = 0.1f * u(rng);
    const float dx = 0.02f * u(rng), dy = -0.015f, phase = 3.0f * u(rng), wet = u(rng) > 0.3f;
    for (int v = 0; v < verts; ++v) {
      const float t = static_cast<float>(v);
      g.position.insert(g.position.end(), {x0 + dx * t + 0.01f * std::sin(phase + 0.7f * t),
                                           y0 + dy * t, z0 + 0.004f * t});
      g.wetness.push_back(wet ? t / verts : 0.0f);
    }
    g.color.insert(g.color.end(), {0.3f, 0.2f, 0.1f});
    g.radius.push_back(s % 8 == 0 ? 0.01f : 0.0012f);
  }
  return g;
}

TEST(StrandLanesTest, ShadingWithLanesGivesTheSumsOfShadingWithout) {
#if !HAIRSIM_THIN_LANES
  GTEST_SKIP() << "built without AVX2: the renderer walks one line at a time";
#endif
  constexpr int kW = 96, kH = 72;
  const StrandGeometry g = WavyStrands(96, 21, 11);  // ~1.7 px and ~0.2 px wide
  const std::vector<float>& radius = g.radius;
  const Vec3 eye(0.0, 0.0, 1.0);
  StrandView view;
  view.view = LookAt(eye, Vec3::Zero(), Vec3(0, 1, 0));
  view.view_proj = Perspective(0.8, static_cast<double>(kW) / kH, 0.1, 10.0) * view.view;
  view.width = kW, view.height = kH;
  view.px_per_m = static_cast<float>(0.5 * kH / std::tan(0.4));
  view.radius = radius.data();
  const std::vector<float> no_body(kW * kH, 1.0f);
  std::vector<float> body = no_body;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if ((x - 40) * (x - 40) + (y - 30) * (y - 30) < 300) body[y * kW + x] = 0.9085f;
  StrandShadeInputs in;
  in.eye = eye;
  in.light_dir = Vec3(0.3, 0.8, 0.5);
  in.light_color = Vec3(1, 1, 1);
  in.ambient = 0.3;
  in.zref = 0.85;
  auto sums = [&](bool lanes, const std::vector<float>& depth) {
    StrandRaster raster(2, lanes);
    in.body_depth = depth.data();
    raster.Shade(g, view, in);
    return raster.Sums();
  };
  const std::vector<uint32_t> with = sums(true, body), without = sums(false, body);
  const std::vector<uint32_t> open = sums(true, no_body);
  ASSERT_EQ(with.size(), static_cast<size_t>(kW * kH * 5));
  size_t hair = 0, hidden = 0;
  for (size_t p = 0; p < with.size() / 5; ++p) {
    hair += with[5 * p + 4] != 0;
    hidden += with[5 * p + 4] < open[5 * p + 4];  // optical depth the body took away
  }
  EXPECT_GT(hair, static_cast<size_t>(kW * kH / 5));  // hair over a fifth of the view
  EXPECT_GT(hidden, 50u);                             // and the body hides some of it
  EXPECT_TRUE(with == without);
}

// The opacity map splatted eight segments at a time (SplatLanes) holds
// the words of the one-segment splat, with strands reaching past the map's
// edges and segments of one to several samples.
TEST(StrandLanesTest, OpacityWithLanesGivesTheMapOfOpacityWithout) {
#if !HAIRSIM_THIN_LANES
  GTEST_SKIP() << "built without AVX2: the renderer splats one segment at a time";
#endif
  constexpr int kSize = 32, kSlices = 8;
  const StrandGeometry g = WavyStrands(96, 21, 5);
  StrandView light;
  light.view = LookAt(Vec3(0.2, 1.0, 0.6), Vec3::Zero(), Vec3(0, 0, 1));
  light.view_proj = Ortho(0.3, 0.1, 3.0) * light.view;  // the strands overhang it
  light.width = light.height = kSize;
  light.px_per_m = kSize / 0.6f;
  light.ortho = true;
  light.radius = g.radius.data();
  HairShading sh;
  sh.alpha_dry = 0.3, sh.alpha_wet = 0.6;
  auto map = [&](bool lanes) {
    StrandRaster raster(2, lanes);
    std::vector<uint32_t> out;
    raster.Opacity(g, light, sh, kSlices, &out);
    return out;
  };
  const std::vector<uint32_t> with = map(true), without = map(false);
  ASSERT_EQ(with.size(), static_cast<size_t>(kSize * kSize * kSlices));
  size_t reached = 0, edge = 0;
  for (int t = 0; t < kSize * kSize; ++t) {
    const bool hair = with[static_cast<size_t>(t) * kSlices + kSlices - 1] != 0;  // prefix: last
    reached += hair;
    edge +=
        hair && (t % kSize == 0 || t % kSize == kSize - 1 || t < kSize || t >= kSize * (kSize - 1));
  }
  EXPECT_GT(reached, static_cast<size_t>(kSize * kSize / 5));
  EXPECT_GT(edge, 10u);  // strands reach the map's edges
  EXPECT_TRUE(with == without);
}

}  // namespace
}  // namespace hairsim
