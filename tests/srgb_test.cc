// The C++ composite's sRGB encoder (renderer/src/srgb.h) against the
// transfer function it tabulates. No GL. Label: unit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "renderer/src/srgb.h"

namespace hairsim {
namespace {

// The code the GLSL composite writes: ToSrgb(c) * 255 + 0.5, truncated.
int Code(float c) {
  return static_cast<int>(LinearToSrgb(c) * 255.0f + 0.5f);
}

TEST(SrgbTest, EncoderGivesTheFormulasCodeForEveryInput) {
  const SrgbEncoder encode;
  int mismatches = 0, steps = 0;
  // Dense over [0, 1] and a little beyond (clamped), plus each code's edge.
  for (int i = -100; i <= 1'100'000; ++i) {
    const float c = static_cast<float>(i) / 1'000'000.0f;
    mismatches += encode(c) != Code(c);
  }
  for (float c = 1e-6f; c < 1.0f; c = std::nextafter(c * 1.001f, 2.0f)) {
    mismatches += encode(c) != Code(c);
    ++steps;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(steps, 10'000);
  EXPECT_EQ(encode(0.0f), 0);
  EXPECT_EQ(encode(1.0f), 255);
  EXPECT_EQ(encode(-1.0f), 0);
  EXPECT_EQ(encode(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(encode(0.5f), 188);  // the sRGB code of linear 0.5
}

}  // namespace
}  // namespace hairsim
