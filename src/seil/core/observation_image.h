#pragma once
// The policy's input: a gripper-centred, top-down orthographic depth image plus the
// holding flag (the second network channel, a constant plane). Frame I: row r runs along
// world +x, column c along world +y (or the gripper's axes when the image turns with its
// yaw); the gripper sits on the corner between the four central pixels.
#include <vector>

namespace seil {

struct ObservationImage {
  int size = 0;                // pixels per side
  std::vector<float> depth_m;  // size * size, row-major: z_gripper - z_point, metres; fingers at 0
  float holding = 0.0f;        // 1 when the gripper holds an object

  float at(int row, int col) const { return depth_m[static_cast<std::size_t>(row) * size + col]; }
  float& at(int row, int col) { return depth_m[static_cast<std::size_t>(row) * size + col]; }
};

}  // namespace seil
