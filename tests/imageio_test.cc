#include <gif_lib.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "seil/core/error.h"
#include "seil/core/rgb_image.h"
#include "seil/imageio/gif_writer.h"
#include "seil/imageio/png_writer.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "imageio";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  fs::remove(path);
  fs::remove(path.string() + ".partial");
  return path.string();
}

// A deterministic image with every channel varying, so that row or channel mix-ups show.
RgbImage gradient(int width, int height, int seed) {
  RgbImage image = RgbImage::blank(width, height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      std::uint8_t* p = image.pixel(row, col);
      p[0] = static_cast<std::uint8_t>(col * 255 / (width - 1));
      p[1] = static_cast<std::uint8_t>(row * 255 / (height - 1));
      p[2] = static_cast<std::uint8_t>((row * 7 + col * 13 + seed * 50) % 256);
    }
  }
  return image;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(RgbImage, FillBorderPaintsOnlyTheEdges) {
  RgbImage image = RgbImage::blank(6, 5);
  fill_border(image, 10, 20, 30, 2);
  EXPECT_EQ(image.pixel(0, 0)[0], 10);
  EXPECT_EQ(image.pixel(4, 5)[2], 30);
  EXPECT_EQ(image.pixel(1, 3)[1], 20);  // second row is inside a 2-pixel border
  EXPECT_EQ(image.pixel(2, 2)[0], 0);   // the centre 2x1 stays black
  EXPECT_EQ(image.pixel(2, 3)[0], 0);
  EXPECT_EQ(image.pixel(2, 4)[0], 10);
}

TEST(Png, RoundTripGivesTheSameBytes) {
  const std::string path = temp_path("round_trip.png");
  const RgbImage image = gradient(37, 23, 1);  // odd sizes: no accidental row padding
  imageio::write_png(path, image);
  const RgbImage back = imageio::read_png(path);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.rgb, image.rgb);
}

TEST(Png, ErrorsNameTheFile) {
  const std::string missing = temp_path("missing.png");
  try {
    imageio::read_png(missing);
    FAIL() << "read_png of a missing file did not throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad_dir = temp_path("no_such_dir") + "/x.png";
  EXPECT_THROW(imageio::write_png(bad_dir, gradient(4, 4, 0)), Error);
  RgbImage inconsistent = gradient(4, 4, 0);
  inconsistent.rgb.pop_back();
  EXPECT_THROW(imageio::write_png(temp_path("inconsistent.png"), inconsistent), Error);
}

TEST(Gif, WritesALoopingAnimation) {
  const std::string path = temp_path("three.gif");
  const int width = 40, height = 30;
  std::vector<RgbImage> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(gradient(width, height, i));
  {
    imageio::GifWriter writer(path, width, height, 10);
    for (const RgbImage& frame : frames) writer.add(frame);
    EXPECT_FALSE(fs::exists(path)) << "the file must appear only at finish()";
    EXPECT_TRUE(fs::exists(path + ".partial"));
    writer.finish();
  }
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));

  const std::string bytes = read_bytes(path);
  EXPECT_EQ(bytes.substr(0, 6), "GIF89a");
  EXPECT_NE(bytes.find("NETSCAPE2.0"), std::string::npos);

  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  ASSERT_NE(gif, nullptr) << GifErrorString(error);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK) << GifErrorString(gif->Error);
  EXPECT_EQ(gif->SWidth, width);
  EXPECT_EQ(gif->SHeight, height);
  ASSERT_EQ(gif->ImageCount, 3);
  ASSERT_NE(gif->SColorMap, nullptr);
  for (int i = 0; i < gif->ImageCount; ++i) {
    const SavedImage& saved = gif->SavedImages[i];
    EXPECT_EQ(saved.ImageDesc.Width, width);
    EXPECT_EQ(saved.ImageDesc.Height, height);
    GraphicsControlBlock control;
    ASSERT_EQ(DGifSavedExtensionToGCB(gif, i, &control), GIF_OK);
    EXPECT_EQ(control.DelayTime, 10);
    // Palette steps are 51 (red, blue) and 42.5 (green): nearest-level error is at most half.
    int worst = 0;
    for (int row = 0; row < height; ++row) {
      for (int col = 0; col < width; ++col) {
        const GifColorType& c = gif->SColorMap->Colors[saved.RasterBits[row * width + col]];
        const std::uint8_t* want = frames[i].pixel(row, col);
        worst = std::max({worst, std::abs(c.Red - want[0]), std::abs(c.Green - want[1]), std::abs(c.Blue - want[2])});
      }
    }
    EXPECT_LE(worst, 26) << "frame " << i;
  }
  DGifCloseFile(gif, &error);
}

TEST(Gif, DestroyedWithoutFinishLeavesNoFile) {
  const std::string path = temp_path("abandoned.gif");
  {
    imageio::GifWriter writer(path, 8, 8);
    writer.add(gradient(8, 8, 0));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(Gif, WrongFrameSizeThrows) {
  const std::string path = temp_path("wrong_size.gif");
  imageio::GifWriter writer(path, 8, 8);
  EXPECT_THROW(writer.add(gradient(9, 8, 0)), Error);
  RgbImage short_buffer = gradient(8, 8, 0);
  short_buffer.rgb.resize(10);
  EXPECT_THROW(writer.add(short_buffer), Error);
  writer.add(gradient(8, 8, 0));  // the writer is still usable
  writer.finish();
  EXPECT_TRUE(fs::exists(path));
}

TEST(Gif, BadArgumentsThrow) {
  EXPECT_THROW(imageio::GifWriter(temp_path("zero.gif"), 0, 8), Error);
  EXPECT_THROW(imageio::GifWriter(temp_path("delay.gif"), 8, 8, -1), Error);
  EXPECT_THROW(imageio::GifWriter(temp_path("no_such_dir") + "/x.gif", 8, 8), Error);
  imageio::GifWriter empty(temp_path("empty.gif"), 8, 8);
  EXPECT_THROW(empty.finish(), Error);
}

}  // namespace
}  // namespace seil
