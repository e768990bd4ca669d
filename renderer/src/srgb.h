// Linear to sRGB, the one home of the transfer function for both
// composites: the GLSL ToSrgb() of kComposite and, for the C++ composite,
// an encoder giving the same 8-bit codes (ToSrgb(c) * 255 + 0.5,
// truncated) from a table. srgb_test holds the encoder to the formula.
#pragma once

#include <cstdint>

namespace hairsim {

// The formula, on a linear value clamped to [0, 1].
float LinearToSrgb(float c);
// Its inverse, on an sRGB value in [0, 1] (for filtering encoded pixels).
float SrgbToLinear(float s);

// GLSL: vec3 ToSrgb(vec3 c), the same formula.
extern const char* const kSrgbGlsl;

// The code q of linear c is the number of thresholds[1..255] at or below c
// (the formula is monotone), found from a 4096-bin table of the code at
// each bin's start and at most one step up (a bin spans less than one
// code: the steepest part, 12.92 * 255 per unit, is 0.8 codes a bin).
class SrgbEncoder {
 public:
  SrgbEncoder();
  uint8_t operator()(float c) const {
    if (!(c > 0.0f)) return 0;  // and NaN, as clamp leaves it to the GPU
    if (c >= 1.0f) return 255;
    int q = bin_code_[static_cast<int>(c * kBins)];
    q += threshold_[q + 1] <= c;
    return static_cast<uint8_t>(q);
  }

 private:
  static constexpr int kBins = 4096;
  float threshold_[257];
  uint8_t bin_code_[kBins + 1];
};

}  // namespace hairsim
