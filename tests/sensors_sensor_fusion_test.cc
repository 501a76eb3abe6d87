#include <gtest/gtest.h>

#include "seil/obs/projection.h"
#include "seil/sensors/sensor_fusion.h"
#include "seil/sensors/synthetic_scene.h"

namespace seil {
namespace {

// A base frame offset from seil's world frame as a real robot's is: W = B + (0.45 - cx, -cy, 0.075).
sensors::WorkspaceCalibration workspace() {
  sensors::WorkspaceCalibration w;
  w.crop = {{-0.727, -0.327}, {-0.205, 0.195}, {-0.09, 0.3}};
  w.table_height = -0.075;
  w.outliers.neighbours = 0;  // the box's points exactly (outlier removal has its own test)
  w.voxel_m = 0.0;
  w.floor.enabled = false;
  return w;
}

sensors::CameraSet two_cameras(int width, int height) {
  const Eigen::Vector3d target_B(-0.527, -0.005, -0.075);
  sensors::CameraSet set;
  set.cameras.push_back(sensors::look_at_camera("left", width, height, 50.0, {-0.527, 0.6, 0.6}, target_B));
  set.cameras.push_back(sensors::look_at_camera("right", width, height, 50.0, {-0.527, -0.61, 0.6}, target_B));
  return set;
}

// A 6 cm cube on the table at W (0.45, 0.05).
const Eigen::AlignedBox3d kBox(Eigen::Vector3d(0.42, 0.02, 0.0), Eigen::Vector3d(0.48, 0.08, 0.06));

std::vector<DepthImage> render(const sensors::SensorFusion& fusion, const sensors::SyntheticScene& scene) {
  std::vector<DepthImage> images;
  for (std::size_t c = 0; c < fusion.cameras().cameras.size(); ++c)
    images.push_back(sensors::render_depth(scene, fusion.deprojector(c)));
  return images;
}

const RobotState kRobotFarAbove{Pose{0.6, -0.15, 0.25, 0.0}, 1.0, false};

TEST(SensorFusion, TwoCamerasOfAKnownBoxGiveItsSurfaces) {
  const sensors::SensorFusion fusion(two_cameras(160, 120), workspace());
  sensors::SyntheticScene scene;
  scene.boxes = {kBox};
  const PointCloud cloud = fusion.fuse(render(fusion, scene), kRobotFarAbove);
  ASSERT_GT(cloud.size(), 1000u);
  std::size_t on_box = 0, on_top = 0, left_face = 0, right_face = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.p_W[i].cast<double>();
    EXPECT_EQ(cloud.segments[i], kSegmentUnlabelled);
    // Every point lies on the table or on the cube, to the 0.5 mm of depth quantisation.
    const bool table = std::abs(p.z()) < 1e-3;
    const bool box = kBox.exteriorDistance(p) < 1e-3;
    EXPECT_TRUE(table || box) << p.transpose();
    if (!box || table) continue;
    ++on_box;
    on_top += std::abs(p.z() - 0.06) < 1e-3;
    left_face += std::abs(p.y() - 0.08) < 1e-3 && p.z() < 0.059;
    right_face += std::abs(p.y() - 0.02) < 1e-3 && p.z() < 0.059;
  }
  EXPECT_GT(on_top, 50u);
  // Each camera sees the face towards it: both faces only because both cameras are fused.
  EXPECT_GT(left_face, 20u);
  EXPECT_GT(right_face, 20u);
  EXPECT_EQ(on_box, on_top + left_face + right_face);
}

TEST(SensorFusion, CropsToTheWorkspaceBox) {
  const sensors::SensorFusion fusion(two_cameras(160, 120), workspace());
  const PointCloud cloud = fusion.fuse(render(fusion, sensors::SyntheticScene{}), kRobotFarAbove);
  ASSERT_GT(cloud.size(), 1000u);
  Eigen::Vector3f lo = cloud.p_W[0], hi = cloud.p_W[0];
  for (const auto& p : cloud.p_W) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // The crop box in W: x 0.25..0.65, y -0.2..0.2; the cameras see the table well beyond it.
  EXPECT_GE(lo.x(), 0.25f - 1e-6f);
  EXPECT_LE(hi.x(), 0.65f + 1e-6f);
  EXPECT_GE(lo.y(), -0.2f - 1e-6f);
  EXPECT_LE(hi.y(), 0.2f + 1e-6f);
  EXPECT_LT(lo.x(), 0.26f);
  EXPECT_GT(hi.y(), 0.19f);
}

TEST(SensorFusion, RemovesTheRobotAndAddsTheFloor) {
  sensors::WorkspaceCalibration w = workspace();
  w.floor.enabled = true;
  w.floor.margin_m = 0.1;
  w.floor.spacing_m = 0.01;
  const sensors::SensorFusion fusion(two_cameras(160, 120), w);
  // The gripper low over the table and the arm above it, as the cameras see them.
  const RobotState robot{Pose{0.45, -0.1, 0.03, 0.0}, 0.5, false};
  sensors::SyntheticScene scene;
  scene.boxes = {Eigen::AlignedBox3d(Eigen::Vector3d(0.43, -0.115, 0.03), Eigen::Vector3d(0.47, -0.085, 0.5)), kBox};
  const PointCloud cloud = fusion.fuse(render(fusion, scene), robot);
  std::size_t floor = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.p_W[i];
    EXPECT_LT(p.z(), 0.05f + 1e-4f) << "the arm (above the gripper's height floor) is removed";
    if (cloud.segments[i] == kSegmentTable) {
      ++floor;
      EXPECT_FLOAT_EQ(p.z(), -0.02f);
      // Outside the crop square (its edge, where the grid meets it, to rounding).
      EXPECT_FALSE(p.x() > 0.2501f && p.x() < 0.6499f && p.y() > -0.1999f && p.y() < 0.1999f) << p.transpose();
    }
  }
  // The floor ring: (0.6 / 0.01 + 1)^2 grid points minus those inside the 0.4 m square.
  EXPECT_EQ(floor, 61u * 61u - 41u * 41u);
  // The projection takes the fused cloud as it takes a simulated one.
  const ObservationImage image = obs::project(cloud, robot);
  EXPECT_EQ(image.size, 128);
}

TEST(SensorFusion, RefusesAnImageOfTheWrongSize) {
  const sensors::SensorFusion fusion(two_cameras(16, 12), workspace());
  std::vector<DepthImage> images = render(fusion, sensors::SyntheticScene{});
  images[1] = DepthImage{8, 12, std::vector<std::uint16_t>(96, 0)};
  try {
    fusion.fuse(images, kRobotFarAbove);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "sensor fusion: camera right: a 8x12 image, but its calibration is 16x12");
  }
}

TEST(SensorFusion, BaseFramePosesMoveToTheWorldFrame) {
  const sensors::SensorFusion fusion(two_cameras(16, 12), workspace());
  const RobotState w = fusion.to_world(RobotState{Pose{-0.527, -0.005, 0.125, 0.4}, 0.3, true});
  EXPECT_NEAR(w.pose.x, 0.45, 1e-12);
  EXPECT_NEAR(w.pose.y, 0.0, 1e-12);
  EXPECT_NEAR(w.pose.z, 0.2, 1e-12);
  EXPECT_EQ(w.pose.yaw, 0.4);
  EXPECT_TRUE(w.holding);
}

}  // namespace
}  // namespace seil
