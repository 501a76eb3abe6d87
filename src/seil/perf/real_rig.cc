#include "seil/perf/real_rig.h"

#include "seil/sensors/synthetic_scene.h"

namespace seil::perf {

RealRig real_rig(double voxel_m) {
  sensors::WorkspaceCalibration w;
  w.crop = {{-0.727, -0.327}, {-0.205, 0.195}, {-0.095, 0.225}};
  w.table_height = -0.075;
  w.voxel_m = voxel_m;
  sensors::CameraSet cameras;
  const Eigen::Vector3d target_B(-0.527, -0.005, -0.075);
  const Eigen::Vector3d eyes_B[3] = {{-0.527, 0.55, 0.55}, {-0.527, -0.56, 0.55}, {-1.15, -0.005, 0.6}};
  for (int c = 0; c < 3; ++c) {
    cameras.cameras.push_back(sensors::look_at_camera("cam" + std::to_string(c), 640, 480, 58.0, eyes_B[c], target_B));
  }
  RealRig rig;
  rig.fusion = std::make_unique<sensors::SensorFusion>(cameras, w);
  rig.robot_W = RobotState{Pose{0.47, 0.02, 0.06, 0.3}, 0.8, false};
  sensors::SyntheticScene scene;
  scene.noise_std_m = 0.001;
  scene.flying_pixels = 0.001;
  const auto box = [](double x, double y, double half, double height) {
    return Eigen::AlignedBox3d(Eigen::Vector3d(x - half, y - half, 0.0), Eigen::Vector3d(x + half, y + half, height));
  };
  scene.boxes = {box(0.40, -0.08, 0.025, 0.05), box(0.52, 0.10, 0.025, 0.05), box(0.40, -0.08, 0.025, 0.1)};
  const Pose& g = rig.robot_W.pose;  // the gripper's palm and the arm above it, axis-aligned
  scene.boxes.emplace_back(Eigen::Vector3d(g.x - 0.06, g.y - 0.02, g.z), Eigen::Vector3d(g.x + 0.06, g.y + 0.02, 0.6));
  for (int c = 0; c < 3; ++c) {
    scene.seed = c;
    rig.images.push_back(sensors::render_depth(scene, rig.fusion->deprojector(c)));
  }
  return rig;
}

}  // namespace seil::perf
