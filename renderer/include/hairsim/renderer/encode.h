// Image encoders: PNG (libpng, zlib level 0-9; 1 is the fast choice for
// previews) and JPEG (libjpeg-turbo, quality 1-100).
#pragma once

#include <string>

#include "hairsim/renderer/scene.h"

namespace hairsim {

Status EncodePng(const Image& image, int compression_level, std::string* out);
Status EncodeJpeg(const Image& image, int quality, std::string* out);
// Decodes a PNG into RGBA8 (for tests and the CLI).
Status DecodePng(const std::string& bytes, Image* out);

}  // namespace hairsim
