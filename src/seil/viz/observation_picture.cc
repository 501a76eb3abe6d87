#include "seil/viz/observation_picture.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace seil::viz {
namespace {

// A few anchors of a viridis-like map, from far (t = 0) to near (t = 1).
std::array<std::uint8_t, 3> colour(double t) {
  static const double anchors[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(static_cast<int>(t), 3);
  const double w = t - i;
  std::array<std::uint8_t, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>((1 - w) * anchors[i][k] + w * anchors[i + 1][k]);
  return out;
}

void put(RgbImage* image, int row, int col, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (row < 0 || col < 0 || row >= image->height || col >= image->width) return;
  std::uint8_t* p = image->pixel(row, col);
  p[0] = r, p[1] = g, p[2] = b;
}

void line(RgbImage* image, double r0, double c0, double r1, double c1, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const int steps = static_cast<int>(std::ceil(std::max(std::abs(r1 - r0), std::abs(c1 - c0)))) + 1;
  for (int i = 0; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    const int row = static_cast<int>(std::lround(r0 + s * (r1 - r0)));
    const int col = static_cast<int>(std::lround(c0 + s * (c1 - c0)));
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) put(image, row + dr, col + dc, r, g, b);
  }
}

}  // namespace

RgbImage observation_picture(const ObservationImage& image, int scale, float max_depth_m) {
  RgbImage picture = RgbImage::blank(image.size * scale, image.size * scale);
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const float d = image.at(r, c);
      const auto rgb = d == 0.0f ? std::array<std::uint8_t, 3>{255, 255, 255} : colour(1.0 - d / max_depth_m);
      for (int i = 0; i < scale; ++i)
        for (int j = 0; j < scale; ++j) put(&picture, r * scale + i, c * scale + j, rgb[0], rgb[1], rgb[2]);
    }
  }
  return picture;
}

void draw_action(RgbImage* picture, const NormalizedAction& action, bool holding) {
  const double centre_r = picture->height / 2.0, centre_c = picture->width / 2.0;
  const double length = picture->height / 3.0;
  const double tip_r = centre_r + action[1] * length, tip_c = centre_c + action[2] * length;
  const bool opens = action[0] > 0.0f;
  const std::uint8_t r = opens ? 40 : 230, g = opens ? 220 : 40, b = 60;
  line(picture, centre_r, centre_c, tip_r, tip_c, r, g, b);
  const double angle = std::atan2(tip_c - centre_c, tip_r - centre_r);
  if (std::hypot(tip_r - centre_r, tip_c - centre_c) > 4) {
    for (double side : {-0.5, 0.5}) {
      line(picture, tip_r, tip_c, tip_r - 10 * std::cos(angle + side), tip_c - 10 * std::sin(angle + side), r, g, b);
    }
  }
  if (holding) fill_border(*picture, 255, 140, 0, 4);
}

RgbImage picture_row(const std::vector<RgbImage>& pictures, int gap) {
  int width = gap, height = 0;
  for (const auto& p : pictures) width += p.width + gap, height = std::max(height, p.height);
  RgbImage row = RgbImage::blank(width, height + 2 * gap);
  std::fill(row.rgb.begin(), row.rgb.end(), 255);
  int x = gap;
  for (const auto& p : pictures) {
    for (int r = 0; r < p.height; ++r) std::copy(p.pixel(r, 0), p.pixel(r, 0) + 3 * p.width, row.pixel(r + gap, x));
    x += p.width + gap;
  }
  return row;
}

}  // namespace seil::viz
