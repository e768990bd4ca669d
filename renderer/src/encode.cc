#include "hairsim/renderer/encode.h"

#include <png.h>
#include <turbojpeg.h>

#include <cstring>

namespace hairsim {

Status EncodePng(const Image& image, int level, std::string* out) {
  if (level < 0 || level > 9) return InvalidArgument("png compression level: must be in [0, 9]");
  if (image.width < 1 || image.height < 1 ||
      image.rgba.size() != static_cast<size_t>(image.width) * image.height * 4)
    return InvalidArgument("image: size does not match its pixels");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return {StatusCode::kInternal, "png: cannot create encoder"};
  }
  out->clear();
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return {StatusCode::kInternal, "png: encoding failed"};
  }
  png_set_write_fn(
      png, out,
      [](png_structp p, png_bytep data, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), n);
      },
      nullptr);
  png_set_compression_level(png, level);
  png_set_filter(png, 0, level <= 1 ? PNG_FILTER_SUB : PNG_ALL_FILTERS);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(
        png, const_cast<png_bytep>(image.rgba.data() + static_cast<size_t>(y) * image.width * 4));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return Status::Ok();
}

Status DecodePng(const std::string& bytes, Image* out) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    return InvalidArgument("png: not a PNG image");
  img.format = PNG_FORMAT_RGBA;
  out->width = static_cast<int>(img.width);
  out->height = static_cast<int>(img.height);
  out->rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out->rgba.data(), 0, nullptr)) {
    png_image_free(&img);
    return InvalidArgument("png: corrupt image");
  }
  return Status::Ok();
}

Status EncodeJpeg(const Image& image, int quality, std::string* out) {
  if (quality < 1 || quality > 100) return InvalidArgument("jpeg quality: must be in [1, 100]");
  if (image.width < 1 || image.height < 1 ||
      image.rgba.size() != static_cast<size_t>(image.width) * image.height * 4)
    return InvalidArgument("image: size does not match its pixels");
  tjhandle tj = tjInitCompress();
  if (tj == nullptr) return {StatusCode::kInternal, "jpeg: cannot create encoder"};
  unsigned char* buf = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(tj, image.rgba.data(), image.width, 0, image.height, TJPF_RGBA, &buf,
                             &size, TJSAMP_420, quality, TJFLAG_FASTDCT);
  if (rc == 0) out->assign(reinterpret_cast<char*>(buf), size);
  const std::string err = rc == 0 ? "" : tjGetErrorStr2(tj);
  tjFree(buf);
  tjDestroy(tj);
  if (rc != 0) return {StatusCode::kInternal, "jpeg: " + err};
  return Status::Ok();
}

}  // namespace hairsim
