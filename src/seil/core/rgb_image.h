#pragma once
// An 8-bit RGB picture: what the scene renderer produces and the PNG / GIF writers consume.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace seil {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes (R, G, B) per pixel, row 0 at the top

  // A black image of the given size.
  static RgbImage blank(int width, int height) {
    RgbImage image;
    image.width = width;
    image.height = height;
    image.rgb.assign(static_cast<std::size_t>(std::max(width, 0)) * std::max(height, 0) * 3, 0);
    return image;
  }

  // True when the size is positive and the buffer holds exactly width * height pixels.
  bool valid() const { return width > 0 && height > 0 && rgb.size() == static_cast<std::size_t>(width) * height * 3; }

  // The 3 bytes of pixel (row, col); no bounds check.
  std::uint8_t* pixel(int row, int col) { return rgb.data() + (static_cast<std::size_t>(row) * width + col) * 3; }
  const std::uint8_t* pixel(int row, int col) const {
    return rgb.data() + (static_cast<std::size_t>(row) * width + col) * 3;
  }
};

// Paints a frame of the given colour `thickness` pixels wide along all four edges (clamped to
// the image), e.g. green or red around a video frame to show an episode's outcome.
inline void fill_border(RgbImage& image, std::uint8_t r, std::uint8_t g, std::uint8_t b, int thickness) {
  if (!image.valid()) return;
  const int t = std::min({std::max(thickness, 0), image.width, image.height});
  for (int row = 0; row < image.height; ++row) {
    const bool edge_row = row < t || row >= image.height - t;
    for (int col = 0; col < image.width; ++col) {
      if (edge_row || col < t || col >= image.width - t) {
        std::uint8_t* p = image.pixel(row, col);
        p[0] = r;
        p[1] = g;
        p[2] = b;
      }
    }
  }
}

}  // namespace seil
