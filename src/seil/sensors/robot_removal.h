#pragma once
// Removing the robot from a real cloud by geometry, as the reference does (no segmentation
// exists on a real robot): everything above the gripper is the arm, and the gripper's own finger
// pads and palm, at its measured opening, are boxes around its known pose.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "seil/core/episode.h"
#include "seil/sensors/calibration.h"

namespace seil::sensors {

class RobotMask {
 public:
  // `robot` in the world frame W (table top at z = 0).
  RobotMask(const RobotRemovalSettings& settings, const RobotState& robot);

  // Whether p_W belongs to the robot: z at or above max(z_gripper, min_height_m), or inside a
  // finger pad or the palm grown by margin_m.
  bool removes(const Eigen::Vector3f& p_W) const {
    if (p_W.z() >= max_z_) return true;
    if ((p_W - centre_W_).cwiseAbs().maxCoeff() > reach_) return false;  // far from the gripper: the common case
    return in_gripper(p_W);
  }

 private:
  bool in_gripper(const Eigen::Vector3f& p_W) const;

  float max_z_;
  Eigen::Vector3f centre_W_;
  float reach_;           // a cube of this half side around centre_W_ holds every box
  Eigen::Matrix3f R_GW_;  // world to gripper
  Eigen::Vector3f p_GW_;
  Eigen::Vector3f lo_G_[3], hi_G_[3];  // the two pads and the palm, in G
};

}  // namespace seil::sensors
