#pragma once
// A real robot's rig as the paper's: three 640 x 480 depth cameras around a table, in a base frame
// offset as the reference's (desk centre (-0.527, -0.005), table top at z = -0.075), seeing a
// table, three blocks and the gripper with the arm above it (which fusion must remove), with
// 1 mm depth noise and 0.1 % flying pixels. `seil bench` and bench/fusion_bench.cc time fusion
// and serving on it.
#include <memory>
#include <vector>

#include "seil/core/depth_image.h"
#include "seil/core/episode.h"
#include "seil/sensors/sensor_fusion.h"

namespace seil::perf {

struct RealRig {
  std::unique_ptr<sensors::SensorFusion> fusion;
  std::vector<DepthImage> images;
  RobotState robot_W;
};

// voxel_m: the workspace's voxel filter (0: none).
RealRig real_rig(double voxel_m);

}  // namespace seil::perf
