#include "seil/imageio/depth_png.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"

namespace seil::imageio {
namespace {

// libpng reports errors by longjmp: the message is kept here and thrown once control is back in
// C++ code, so that no exception crosses libpng's C frames.
struct PngContext {
  char message[256] = "unknown libpng error";
  std::string* bytes = nullptr;  // writing: the encoded file
};

void on_error(png_structp png, png_const_charp message) {
  auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(context->message, sizeof(context->message), "%s", message);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void on_write(png_structp png, png_bytep data, png_size_t size) {
  auto* context = static_cast<PngContext*>(png_get_error_ptr(png));
  context->bytes->append(reinterpret_cast<const char*>(data), size);
}
void on_flush(png_structp) {}

// Encodes into `bytes`; false (with context.message) on failure. Big-endian samples, as PNG
// stores them: png_set_swap converts from the host's order.
bool encode(const DepthImage& image, std::string* bytes, PngContext* context) {
  context->bytes = bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(image.height);
  for (int r = 0; r < image.height; ++r) {
    rows[r] = reinterpret_cast<png_bytep>(const_cast<std::uint16_t*>(image.units.data()) +
                                          static_cast<std::size_t>(r) * image.width);
  }
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, nullptr, on_write, on_flush);
  png_set_IHDR(png, info, image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);  // depth noise defeats higher levels; speed matters on a robot
  png_write_info(png, info);
  png_set_swap(png);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Decodes the open file into `image`; "" on success, else what is wrong.
std::string decode(std::FILE* file, DepthImage* image, PngContext* context) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, context, on_error, on_warning);
  if (png == nullptr) return "cannot start libpng";
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows;
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return context->message;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const int depth = png_get_bit_depth(png, info);
  const int colour = png_get_color_type(png, info);
  if (depth != 16 || colour != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "expected a 16-bit greyscale PNG, got " + std::to_string(depth) + "-bit " +
           (colour == PNG_COLOR_TYPE_GRAY ? "greyscale" : "colour");
  }
  image->width = static_cast<int>(png_get_image_width(png, info));
  image->height = static_cast<int>(png_get_image_height(png, info));
  image->units.assign(static_cast<std::size_t>(image->width) * image->height, 0);
  rows.resize(image->height);
  for (int r = 0; r < image->height; ++r) {
    rows[r] = reinterpret_cast<png_bytep>(image->units.data() + static_cast<std::size_t>(r) * image->width);
  }
  png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return "";
}

}  // namespace

void write_depth_png(const std::string& path, const DepthImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.units.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw Error(path + ": cannot write PNG: image is empty or its buffer does not match " +
                std::to_string(image.width) + "x" + std::to_string(image.height));
  }
  std::string bytes;
  PngContext context;
  if (!encode(image, &bytes, &context)) throw Error(path + ": cannot encode PNG: " + context.message);
  write_file_atomically(path, bytes);
}

DepthImage read_depth_png(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw system_error(path, "read depth image", errno);
  DepthImage image;
  PngContext context;
  const std::string problem = decode(file, &image, &context);
  std::fclose(file);
  if (!problem.empty()) throw Error(path + ": cannot read depth PNG: " + problem);
  return image;
}

}  // namespace seil::imageio
