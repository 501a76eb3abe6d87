#pragma once
// 16-bit greyscale PNG files of depth images (core/depth_image.h): the on-disk form robot-side
// programs write (OpenCV's imwrite of a CV_16U image, librealsense's depth frames), read and
// written value for value, with no gamma or colour conversion.
#include <string>

#include "seil/core/depth_image.h"

namespace seil::imageio {

// Writes `image` to `path` atomically. Throws seil::Error naming the file.
void write_depth_png(const std::string& path, const DepthImage& image);

// Reads a 16-bit greyscale PNG. Anything else (8-bit, colour, not a PNG, a missing file) is a
// seil::Error naming the file and what it holds instead.
DepthImage read_depth_png(const std::string& path);

}  // namespace seil::imageio
