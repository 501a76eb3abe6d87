#include "seil/imageio/png_writer.h"

#include <png.h>

#include <cstring>

#include "seil/core/error.h"

namespace seil {
namespace {

// libpng's simplified API reports failures in a fixed-size message buffer instead of longjmp,
// which keeps this file free of setjmp.
Error png_error(const std::string& path, const char* what, const png_image& png) {
  std::string detail = png.message[0] != '\0' ? png.message : "unknown libpng error";
  return Error(path + ": " + what + ": " + detail);
}

}  // namespace

void write_png(const std::string& path, const RgbImage& image) {
  if (!image.valid()) {
    throw Error(path + ": cannot write PNG: image is empty or its buffer does not match " +
                std::to_string(image.width) + "x" + std::to_string(image.height));
  }
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const png_int_32 row_stride = image.width * 3;
  if (!png_image_write_to_file(&png, path.c_str(), /*convert_to_8bit=*/0, image.rgb.data(), row_stride,
                               /*colormap=*/nullptr)) {
    throw png_error(path, "cannot write PNG", png);
  }
}

RgbImage read_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    throw png_error(path, "cannot read PNG", png);
  }
  png.format = PNG_FORMAT_RGB;
  RgbImage image = RgbImage::blank(static_cast<int>(png.width), static_cast<int>(png.height));
  if (image.rgb.size() != PNG_IMAGE_SIZE(png)) {
    png_image_free(&png);
    throw Error(path + ": cannot read PNG: unexpected decoded size");
  }
  if (!png_image_finish_read(&png, /*background=*/nullptr, image.rgb.data(), image.width * 3,
                             /*colormap=*/nullptr)) {
    throw png_error(path, "cannot read PNG", png);
  }
  return image;
}

}  // namespace seil
