// Supersampling's last step: a frame drawn `factor` times as wide and as
// high, averaged down a factor x factor block to a pixel.
#pragma once

#include "hairsim/renderer/scene.h"

namespace hairsim {

// `in` (sRGB RGBA8, straight alpha) to `out`, in/factor pixels on each side
// (both divisible). The mean is taken in linear light and weighted by
// alpha, as premultiplied colour blends, so a strand's edge fades as it
// would over the pixel, and a fully transparent sample adds no colour.
// factor 1 copies.
Status DownsampleImage(const Image& in, int factor, Image* out);

}  // namespace hairsim
