#pragma once
// A real depth camera's image as it comes off the sensor or out of a 16-bit PNG: one unsigned
// integer per pixel, row-major, in units of the camera's depth scale (cameras.json); 0 = no return.
#include <cstdint>
#include <vector>

namespace seil {

struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> units;

  std::uint16_t at(int row, int col) const { return units[static_cast<std::size_t>(row) * width + col]; }
};

}  // namespace seil
