// Supersampling's reduction (renderer/include/hairsim/renderer/downsample.h):
// means in linear light, weighted by alpha.
#include "hairsim/renderer/downsample.h"

#include <gtest/gtest.h>

namespace hairsim {
namespace {

Image Block(std::initializer_list<std::array<uint8_t, 4>> pixels, int w, int h) {
  Image img;
  img.width = w;
  img.height = h;
  for (const auto& p : pixels) img.rgba.insert(img.rgba.end(), p.begin(), p.end());
  return img;
}

TEST(Downsample, AveragesInLinearLightNotInCodes) {
  // Black and white, half each: linear 0.5 is sRGB code 188, not 128.
  const Image in =
      Block({{0, 0, 0, 255}, {255, 255, 255, 255}, {0, 0, 0, 255}, {255, 255, 255, 255}}, 2, 2);
  Image out;
  ASSERT_TRUE(DownsampleImage(in, 2, &out).ok());
  ASSERT_EQ(out.width, 1);
  ASSERT_EQ(out.height, 1);
  EXPECT_NEAR(out.rgba[0], 188, 1);
  EXPECT_EQ(out.rgba[3], 255);
}

TEST(Downsample, TransparentSamplesAddCoverageButNoColour) {
  // One red sample over three transparent ones (whatever their colour).
  const Image in = Block({{255, 0, 0, 255}, {0, 255, 0, 0}, {0, 0, 255, 0}, {9, 9, 9, 0}}, 2, 2);
  Image out;
  ASSERT_TRUE(DownsampleImage(in, 2, &out).ok());
  EXPECT_EQ(out.rgba[0], 255);
  EXPECT_EQ(out.rgba[1], 0);
  EXPECT_EQ(out.rgba[2], 0);
  EXPECT_EQ(out.rgba[3], 64);  // a quarter covered
}

TEST(Downsample, FactorOneCopiesAndAMismatchIsRefused) {
  const Image in = Block({{1, 2, 3, 255}, {4, 5, 6, 255}, {7, 8, 9, 255}}, 3, 1);
  Image out;
  ASSERT_TRUE(DownsampleImage(in, 1, &out).ok());
  EXPECT_EQ(out.rgba, in.rgba);
  const Status s = DownsampleImage(in, 2, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("supersample"), std::string::npos);
}

}  // namespace
}  // namespace hairsim
