#include "srgb.h"

#include <algorithm>
#include <cmath>

namespace hairsim {

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c < 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float SrgbToLinear(float s) {
  s = std::clamp(s, 0.0f, 1.0f);
  return s < 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

const char* const kSrgbGlsl = R"(
vec3 ToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
)";

SrgbEncoder::SrgbEncoder() {
  auto code = [](float c) { return static_cast<int>(LinearToSrgb(c) * 255.0f + 0.5f); };
  threshold_[0] = -1e30f;
  for (int q = 1; q < 256; ++q) {  // the least float with code(c) >= q
    float lo = 0.0f, hi = 1.0f;
    for (int i = 0; i < 40; ++i) {
      const float mid = 0.5f * (lo + hi);
      (code(mid) >= q ? hi : lo) = mid;
    }
    threshold_[q] = hi;
  }
  threshold_[256] = 1e30f;
  for (int b = 0; b <= kBins; ++b) {
    const float c = static_cast<float>(b) / kBins;
    int q = 0;
    while (q < 255 && threshold_[q + 1] <= c) ++q;
    bin_code_[b] = static_cast<uint8_t>(q);
  }
}

}  // namespace hairsim
