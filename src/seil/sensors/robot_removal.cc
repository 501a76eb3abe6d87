#include "seil/sensors/robot_removal.h"

#include <algorithm>

#include "seil/core/gripper_geometry.h"

namespace seil::sensors {

RobotMask::RobotMask(const RobotRemovalSettings& settings, const RobotState& robot) {
  const Pose& pose = robot.pose;
  max_z_ = static_cast<float>(std::max(pose.z, settings.min_height_m));
  centre_W_ = pose.position().cast<float>();
  const Eigen::Isometry3d X_GW = pose.transform().inverse();
  R_GW_ = X_GW.rotation().cast<float>();
  p_GW_ = X_GW.translation().cast<float>();
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(settings.margin_m);
  const double opening = std::clamp(robot.opening, 0.0, 1.0);
  const Eigen::Vector3d centres[3] = {GripperGeometry::pad_centre_G(0, opening),
                                      GripperGeometry::pad_centre_G(1, opening), GripperGeometry::palm_centre_G()};
  const Eigen::Vector3d halves[3] = {GripperGeometry::pad_half_size(), GripperGeometry::pad_half_size(),
                                     GripperGeometry::palm_half_size()};
  double reach = 0.0;
  for (int b = 0; b < 3; ++b) {
    lo_G_[b] = (centres[b] - halves[b] - grow).cast<float>();
    hi_G_[b] = (centres[b] + halves[b] + grow).cast<float>();
    reach = std::max({reach, lo_G_[b].cast<double>().norm(), hi_G_[b].cast<double>().norm()});
  }
  reach_ = static_cast<float>(reach);
}

bool RobotMask::in_gripper(const Eigen::Vector3f& p_W) const {
  const Eigen::Vector3f p_G = R_GW_ * p_W + p_GW_;
  for (int b = 0; b < 3; ++b) {
    if ((p_G.array() >= lo_G_[b].array()).all() && (p_G.array() <= hi_G_[b].array()).all()) return true;
  }
  return false;
}

}  // namespace seil::sensors
