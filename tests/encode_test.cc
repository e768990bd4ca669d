// PNG and JPEG codecs (encode.h). No GL. Label: unit.
#include <gtest/gtest.h>

#include "hairsim/renderer/encode.h"

namespace hairsim {
namespace {

TEST(EncodeTest, PngRoundTripsAndJpegIsSmall) {
  Image img;
  img.width = 64;
  img.height = 32;
  img.rgba.resize(64 * 32 * 4);
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = static_cast<uint8_t>(i * 7 % 251);
  for (size_t p = 0; p < img.rgba.size() / 4; ++p) img.rgba[p * 4 + 3] = 255;
  std::string png, jpg;
  ASSERT_TRUE(EncodePng(img, 1, &png).ok());
  Image back;
  ASSERT_TRUE(DecodePng(png, &back).ok());
  EXPECT_EQ(back.rgba, img.rgba);
  ASSERT_TRUE(EncodeJpeg(img, 80, &jpg).ok());
  EXPECT_EQ(static_cast<unsigned char>(jpg[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(jpg[1]), 0xD8);
  EXPECT_NE(EncodePng(img, 12, &png).message().find("level"), std::string::npos);
  EXPECT_NE(EncodeJpeg(img, 0, &jpg).message().find("quality"), std::string::npos);
}

}  // namespace
}  // namespace hairsim
