#include <gtest/gtest.h>

#include <filesystem>

#include "error_of.h"
#include "seil/core/rgb_image.h"
#include "seil/imageio/depth_png.h"
#include "seil/imageio/png_writer.h"

namespace seil {
namespace {

std::string tmp(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(SEIL_TEST_TMP) / "imageio_depth_png";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(DepthPng, RoundTripsEverySixteenBitValue) {
  DepthImage image{256, 256, {}};
  // An odd multiplier permutes the 16-bit values: each appears once (unsigned, so it wraps).
  for (std::uint32_t i = 0; i < 65536; ++i) image.units.push_back(static_cast<std::uint16_t>((i * 40503u) & 0xFFFFu));
  imageio::write_depth_png(tmp("all.png"), image);
  const DepthImage got = imageio::read_depth_png(tmp("all.png"));
  EXPECT_EQ(got.width, 256);
  EXPECT_EQ(got.height, 256);
  EXPECT_EQ(got.units, image.units);
}

TEST(DepthPng, RefusesAnEightBitColourPngAndAMissingFile) {
  imageio::write_png(tmp("rgb.png"), RgbImage::blank(4, 3));
  EXPECT_EQ(testing::error_of([&] { imageio::read_depth_png(tmp("rgb.png")); }),
            tmp("rgb.png") + ": cannot read depth PNG: expected a 16-bit greyscale PNG, got 8-bit colour");
  EXPECT_EQ(testing::error_of([&] { imageio::read_depth_png(tmp("none.png")); }),
            tmp("none.png") + ": cannot read depth image: No such file or directory");
}

}  // namespace
}  // namespace seil
