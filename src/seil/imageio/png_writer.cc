#include "seil/imageio/png_writer.h"

#include <png.h>

#include <cstring>
#include <string>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"

namespace seil::imageio {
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
  // Encoded in memory, then written atomically: libpng's own file writer loses errno's reason
  // for a failed write and leaves half a file behind.
  png_alloc_size_t size = 0;
  if (!png_image_write_get_memory_size(png, size, /*convert_to_8_bit=*/0, image.rgb.data(), row_stride,
                                       /*colormap=*/nullptr)) {
    throw png_error(path, "cannot encode PNG", png);
  }
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&png, bytes.data(), &size, /*convert_to_8_bit=*/0, image.rgb.data(), row_stride,
                                 /*colormap=*/nullptr)) {
    throw png_error(path, "cannot encode PNG", png);
  }
  bytes.resize(size);
  write_file_atomically(path, bytes);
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

}  // namespace seil::imageio
