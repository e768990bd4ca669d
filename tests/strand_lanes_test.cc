// The renderer's AVX2 lanes give the bits of the one-at-a-time code they
// stand for: the thin strand walk eight lines at a time (strand_walk8.h)
// every fragment of the one-line walk (strand_walk.h), the same indices,
// t, depth and coverage, for lines at every angle and length, crossing
// the view's edges, and lanes left empty; the shadow at a strand's
// segments eight at a time (SegmentShadows) SegmentShadow's, inside and
// outside both shadow maps. No GL. Label: unit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <tuple>
#include <vector>

#include "renderer/src/strand_lighting.h"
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

}  // namespace
}  // namespace hairsim
