#pragma once
// Any number of calibrated depth cameras -> the fused world-frame cloud the policy's projection
// reads, in the reference's order (spec: "Fusing the clouds"): invalid depth dropped,
// deprojection with the intrinsics and X_BC, robot removal by the gripper's pose, the workspace
// crop, one point per voxel, statistical outlier removal, the synthetic floor. The result is the
// same PointCloud a simulated rig's fuse_frames() gives, so projection, Transition Simulation
// and training take it unchanged.
#include <vector>

#include "seil/core/depth_image.h"
#include "seil/core/episode.h"
#include "seil/core/point_cloud.h"
#include "seil/core/pose.h"
#include "seil/sensors/calibration.h"
#include "seil/sensors/deprojection.h"

namespace seil::sensors {

// Where one fusion's time went, in milliseconds.
struct FusionTimings {
  double deproject_ms = 0.0;  // with the invalid depth, robot removal and crop (one pass)
  double voxel_ms = 0.0;
  double outliers_ms = 0.0;
  double floor_ms = 0.0;
  std::size_t deprojected = 0, voxels = 0, removed_outliers = 0;
};

class SensorFusion {
 public:
  // Throws seil::Error if the workspace's crop box does not lie in the cameras' world.
  SensorFusion(const CameraSet& cameras, const WorkspaceCalibration& workspace);

  const CameraSet& cameras() const { return cameras_; }
  const WorkspaceCalibration& workspace() const { return workspace_; }
  // seil's world frame in the base frame's terms (calibration.h).
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }
  const Deprojector& deprojector(std::size_t camera) const { return deprojectors_.at(camera); }

  // The robot state as the robot reports it (base frame) -> world frame: a translation, the yaw,
  // the opening and the holding flag unchanged.
  RobotState to_world(const RobotState& robot_B) const;

  // One image per camera, in the order of cameras.json, each of its camera's size (throws
  // seil::Error naming the camera otherwise). `robot_W` in the world frame.
  PointCloud fuse(const std::vector<DepthImage>& images, const RobotState& robot_W,
                  FusionTimings* timings = nullptr) const;
  // fuse's first stage alone: the valid depth of every camera deprojected into the world frame,
  // the robot's points and those outside the crop box dropped; appended to `points`.
  void select_points(const std::vector<DepthImage>& images, const RobotState& robot_W,
                     std::vector<Eigen::Vector3f>* points) const;

 private:
  CameraSet cameras_;
  WorkspaceCalibration workspace_;
  Eigen::Isometry3d X_WB_;
  Eigen::Vector3f crop_lo_W_, crop_hi_W_;
  std::vector<Deprojector> deprojectors_;
  std::vector<Eigen::Vector3f> floor_;  // the same every step: built once
};

}  // namespace seil::sensors
