#pragma once
// The set of depth cameras whose fused cloud is the state. The default mirrors the
// reference: two cameras at (0.45, +-0.5, 1.0) looking at (0.45, 0, 0).
#include <vector>

#include "seil/sim/depth_camera.h"

namespace seil::sim {

struct CameraRigConfig {
  std::vector<DepthCameraConfig> cameras;

  // 256 px gives at most about 3 mm per camera pixel on the table (2.8 mm across the
  // cameras' line of sight, 3.1 mm along it), finer than the 4.7 mm observation pixel.
  static CameraRigConfig reference(int resolution = 256);
};

}  // namespace seil::sim
