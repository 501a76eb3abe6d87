#include "seil/imageio/gif_writer.h"

#include <gif_lib.h>

#include <array>
#include <cstdint>
#include <vector>

#include "seil/core/error.h"

namespace seil::imageio {
namespace {

constexpr int kRedLevels = 6;
constexpr int kGreenLevels = 7;  // the eye is most sensitive to green: it gets the extra level
constexpr int kBlueLevels = 6;
constexpr int kPaletteSize = 256;  // GIF colour tables have power-of-two sizes; 252 used

std::uint8_t level_value(int level, int levels) {
  return static_cast<std::uint8_t>((level * 255 + (levels - 1) / 2) / (levels - 1));
}

// Nearest level of each 8-bit value, premultiplied by the channel's stride in the palette, so
// that a pixel's index is the sum of three table lookups.
struct QuantizeTables {
  std::array<std::uint8_t, 256> r{}, g{}, b{};
  QuantizeTables() {
    for (int v = 0; v < 256; ++v) {
      r[v] = static_cast<std::uint8_t>(((v * (kRedLevels - 1) + 127) / 255) * kGreenLevels * kBlueLevels);
      g[v] = static_cast<std::uint8_t>(((v * (kGreenLevels - 1) + 127) / 255) * kBlueLevels);
      b[v] = static_cast<std::uint8_t>((v * (kBlueLevels - 1) + 127) / 255);
    }
  }
};

const QuantizeTables& quantize_tables() {
  static const QuantizeTables tables;
  return tables;
}

std::vector<GifColorType> fixed_palette() {
  std::vector<GifColorType> colors(kPaletteSize, GifColorType{0, 0, 0});
  int index = 0;
  for (int r = 0; r < kRedLevels; ++r) {
    for (int g = 0; g < kGreenLevels; ++g) {
      for (int b = 0; b < kBlueLevels; ++b) {
        colors[index++] =
            GifColorType{level_value(r, kRedLevels), level_value(g, kGreenLevels), level_value(b, kBlueLevels)};
      }
    }
  }
  return colors;
}

std::string gif_error(const std::string& path, const char* what, int code) {
  const char* detail = GifErrorString(code);
  return path + ": " + what + ": " + (detail != nullptr ? detail : "unknown giflib error");
}

// The NETSCAPE2.0 application extension: loop count 0 means "forever".
bool put_loop_extension(GifFileType* gif) {
  static const char kApplication[] = "NETSCAPE2.0";
  const GifByteType loop_forever[3] = {1, 0, 0};  // sub-block id 1, then the count (little-endian)
  return EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_OK &&
         EGifPutExtensionBlock(gif, 11, kApplication) == GIF_OK &&
         EGifPutExtensionBlock(gif, 3, loop_forever) == GIF_OK && EGifPutExtensionTrailer(gif) == GIF_OK;
}

int write_to_file(GifFileType* gif, const GifByteType* bytes, int size) {
  return static_cast<AtomicFile*>(gif->UserData)->try_write(bytes, static_cast<std::size_t>(size)) ? size : 0;
}

}  // namespace

GifWriter::GifWriter(const std::string& path, int width, int height, int delay_centiseconds)
    : path_(path), width_(width), height_(height), delay_centiseconds_(delay_centiseconds) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw Error(path + ": GIF size must be 1..65535 pixels per side, got " + std::to_string(width) + "x" +
                std::to_string(height));
  }
  if (delay_centiseconds < 0 || delay_centiseconds > 65535) {
    throw Error(path + ": GIF frame delay must be 0..65535 centiseconds, got " + std::to_string(delay_centiseconds));
  }
  file_ = std::make_unique<AtomicFile>(path);
  int code = 0;
  gif_ = EGifOpen(file_.get(), write_to_file, &code);
  if (gif_ == nullptr) {
    abandon();
    throw Error(gif_error(path, "cannot create GIF", code));
  }

  // Version 89a is needed for the loop and delay extensions; giflib writes 87a unless told.
  EGifSetGifVersion(gif_, true);
  const std::vector<GifColorType> colors = fixed_palette();
  ColorMapObject* palette = GifMakeMapObject(kPaletteSize, colors.data());
  const bool ok = palette != nullptr &&
                  EGifPutScreenDesc(gif_, width, height, /*ColorRes=*/8, /*BackGround=*/0, palette) == GIF_OK &&
                  put_loop_extension(gif_);
  GifFreeMapObject(palette);  // EGifPutScreenDesc keeps its own copy
  if (!ok) {
    const int error = gif_->Error;
    const std::string message = failure("cannot write GIF header", error);
    abandon();
    throw Error(message);
  }
}

GifWriter::~GifWriter() {
  if (!finished_) abandon();
}

void GifWriter::abandon() noexcept {
  if (gif_ != nullptr) {
    int code = 0;
    EGifCloseFile(gif_, &code);  // frees gif_ even when it fails
    gif_ = nullptr;
  }
  file_.reset();  // removes the partial file
}

std::string GifWriter::failure(const char* what, int code) const {
  if (file_ && !file_->failure_message().empty()) return file_->failure_message();
  return gif_error(file_ ? file_->partial_path() : path_, what, code);
}

void GifWriter::add(const RgbImage& frame) {
  if (finished_ || gif_ == nullptr) throw Error(path_ + ": GIF frame added after finish()");
  if (frame.width != width_ || frame.height != height_ || !frame.valid()) {
    throw Error(path_ + ": GIF frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + " (" +
                std::to_string(frame.rgb.size()) + " bytes), the animation is " + std::to_string(width_) + "x" +
                std::to_string(height_));
  }
  GraphicsControlBlock control;
  control.DisposalMode = DISPOSAL_UNSPECIFIED;
  control.UserInputFlag = false;
  control.DelayTime = delay_centiseconds_;
  control.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType extension[4];
  const size_t extension_size = EGifGCBToExtension(&control, extension);
  if (EGifPutExtension(gif_, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(extension_size), extension) != GIF_OK ||
      EGifPutImageDesc(gif_, 0, 0, width_, height_, /*GifInterlace=*/false, /*GifColorMap=*/nullptr) != GIF_OK) {
    throw Error(failure("cannot write GIF frame", gif_->Error));
  }
  const QuantizeTables& q = quantize_tables();
  std::vector<GifPixelType> line(width_);
  for (int row = 0; row < height_; ++row) {
    const std::uint8_t* p = frame.pixel(row, 0);
    for (int col = 0; col < width_; ++col, p += 3) line[col] = q.r[p[0]] + q.g[p[1]] + q.b[p[2]];
    if (EGifPutLine(gif_, line.data(), width_) != GIF_OK) {
      throw Error(failure("cannot write GIF frame", gif_->Error));
    }
  }
  ++frames_;
}

void GifWriter::finish() {
  if (finished_) return;
  if (gif_ == nullptr) throw Error(path_ + ": GIF writer already failed");
  if (frames_ == 0) throw Error(path_ + ": GIF has no frames");
  int code = 0;
  const int closed = EGifCloseFile(gif_, &code);
  gif_ = nullptr;
  if (closed != GIF_OK) throw Error(failure("cannot finish GIF", code));
  file_->commit();
  finished_ = true;
}

}  // namespace seil::imageio
