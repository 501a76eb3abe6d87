#include "seil/sim/camera_rig.h"

namespace seil::sim {

CameraRigConfig CameraRigConfig::reference(int resolution) {
  CameraRigConfig rig;
  for (int side = 0; side < 2; ++side) {
    DepthCameraConfig c;
    c.name = side == 0 ? "cam_left" : "cam_right";
    c.eye_W = Eigen::Vector3d(0.45, side == 0 ? 0.5 : -0.5, 1.0);
    c.target_W = Eigen::Vector3d(0.45, 0.0, 0.0);
    c.resolution = resolution;
    rig.cameras.push_back(c);
  }
  return rig;
}

}  // namespace seil::sim
