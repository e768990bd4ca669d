#include "hairsim/renderer/downsample.h"

#include <array>
#include <string>

#include "srgb.h"

namespace hairsim {

Status DownsampleImage(const Image& in, int factor, Image* out) {
  if (factor < 1 || in.width % factor != 0 || in.height % factor != 0 ||
      in.rgba.size() != static_cast<size_t>(in.width) * in.height * 4)
    return InvalidArgument("supersample: a " + std::to_string(in.width) + "x" +
                           std::to_string(in.height) + " image does not reduce by " +
                           std::to_string(factor));
  static const std::array<float, 256> linear = [] {
    std::array<float, 256> t{};
    for (int q = 0; q < 256; ++q) t[q] = SrgbToLinear(q / 255.0f);
    return t;
  }();
  static const SrgbEncoder encode;
  const int w = in.width / factor, h = in.height / factor;
  out->width = w;
  out->height = h;
  out->rgba.assign(static_cast<size_t>(w) * h * 4, 0);
  const float samples = static_cast<float>(factor * factor);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // premultiplied linear RGB, alpha
      for (int sy = 0; sy < factor; ++sy) {
        const uint8_t* row = &in.rgba[4 * ((static_cast<size_t>(y) * factor + sy) * in.width +
                                           static_cast<size_t>(x) * factor)];
        for (int sx = 0; sx < factor; ++sx) {
          const uint8_t* p = row + 4 * sx;
          const float a = p[3] / 255.0f;
          for (int k = 0; k < 3; ++k) sum[k] += a * linear[p[k]];
          sum[3] += a;
        }
      }
      uint8_t* o = &out->rgba[4 * (static_cast<size_t>(y) * w + x)];
      const float unpremultiply = sum[3] > 0.0f ? 1.0f / sum[3] : 0.0f;
      for (int k = 0; k < 3; ++k) o[k] = encode(sum[k] * unpremultiply);
      o[3] = static_cast<uint8_t>(sum[3] / samples * 255.0f + 0.5f);
    }
  return Status::Ok();
}

}  // namespace hairsim
