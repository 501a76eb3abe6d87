#pragma once
// PNG files of RgbImages (8-bit RGB, no alpha), through libpng.
#include <string>

#include "seil/core/rgb_image.h"

namespace seil::imageio {

// Writes `image` to `path`, replacing any file there. Throws seil::Error naming the file.
void write_png(const std::string& path, const RgbImage& image);

// Reads any PNG libpng understands, converted to 8-bit RGB (alpha composited on black, grey
// expanded). Throws seil::Error naming the file.
RgbImage read_png(const std::string& path);

}  // namespace seil::imageio
