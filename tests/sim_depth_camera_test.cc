#include <gtest/gtest.h>

#include <cmath>

#include "seil/core/camera_frame.h"
#include "seil/sim/depth_camera.h"
#include "seil/sim/simulation.h"
#include "test_scenes.h"

namespace seil {
namespace {

using testing::cube_scene;

TEST(DepthCamera, IntrinsicsFollowFieldOfView) {
  sim::DepthCameraConfig c;
  c.resolution = 100;
  c.fovy_deg = 90.0;
  const sim::DepthCamera camera(c);
  EXPECT_NEAR(camera.intrinsics().fy, 50.0, 1e-9);
  EXPECT_NEAR(camera.intrinsics().cx, 50.0, 1e-12);
  // The optical axis points from the eye to the target.
  const Eigen::Vector3d z_W = camera.X_WC().linear().col(2);
  EXPECT_NEAR(z_W.dot((c.target_W - c.eye_W).normalized()), 1.0, 1e-12);
}

TEST(DepthCamera, TableAppearsAtZeroHeight) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.3, 0.18, 0.025}, 0.0);
  const PointCloud cloud = fuse_frames(sim.capture());
  int table = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.segments[i] != kSegmentTable) continue;
    ++table;
    EXPECT_NEAR(cloud.p_W[i].z(), 0.0f, 1e-5f);
  }
  EXPECT_GT(table, 100000);
}

TEST(DepthCamera, CubeAppearsAtItsPlaceAndSize) {
  sim::Simulation sim = cube_scene();
  const Eigen::Vector3d centre(0.40, 0.05, 0.025);
  sim.place_object(0, centre, 0.0);
  // Move the gripper away so that it hides nothing of the cube.
  sim.step(Action{1.0, 0.02, -0.02, 0.02, 0});
  const PointCloud cloud = fuse_frames(sim.capture());
  const float footprint = 0.0035f;  // one camera pixel on the table is at most about 3 mm
  Eigen::Vector3f lo(1, 1, 1), hi(-1, -1, -1);
  int n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.segments[i] != kSegmentObject0) continue;
    ++n;
    const Eigen::Vector3f d = cloud.p_W[i] - centre.cast<float>();
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 0.025f + 1e-4f);  // on the cube's surface, not outside it
    lo = lo.cwiseMin(cloud.p_W[i]);
    hi = hi.cwiseMax(cloud.p_W[i]);
  }
  EXPECT_GT(n, 200);
  EXPECT_NEAR(lo.x(), 0.375f, footprint);
  EXPECT_NEAR(hi.x(), 0.425f, footprint);
  EXPECT_NEAR(lo.y(), 0.025f, footprint);
  EXPECT_NEAR(hi.y(), 0.075f, footprint);
  EXPECT_NEAR(hi.z(), 0.05f, 3e-4f);  // the cube rests a fraction of a millimetre into the table
}

TEST(DepthCamera, GripperIsSegmentedOutOfTheCloud) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.3, -0.15, 0.025}, 0.0);
  for (int i = 0; i < 5; ++i) sim.step(Action{1.0, 0, 0, -0.02, 0});  // gripper down to z = 0.1
  const std::vector<CameraFrame> frames = sim.capture();
  int gripper_pixels = 0;
  for (const auto& f : frames)
    for (SegmentLabel s : f.segments) gripper_pixels += s == kSegmentGripper;
  EXPECT_GT(gripper_pixels, 500);  // the cameras do see it...
  const PointCloud cloud = fuse_frames(frames);
  const Pose g = sim.robot_state().pose;
  for (std::size_t i = 0; i < cloud.size(); ++i) {  // ...but the cloud holds none of it
    EXPECT_NE(cloud.segments[i], kSegmentGripper);
    const Eigen::Vector3f d = cloud.p_W[i] - g.position().cast<float>();
    const bool inside = std::abs(d.x()) < 0.06f && std::abs(d.y()) < 0.02f && d.z() > 0.001f && d.z() < 0.16f;
    EXPECT_FALSE(inside) << "point " << cloud.p_W[i].transpose() << " lies in the gripper's volume";
  }
}

TEST(DepthCamera, FusedCloudLeavesNoHoleInTheObservationSquare) {
  // The 128 x 128, 0.6 m observation square around the start pose: every 4.6875 mm cell
  // receives at least one table point from the default rig (256 px cameras). The cube is
  // put outside the square: behind an object the table is occluded, a shadow and not a
  // sampling hole.
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.9, 0.5, 0.025}, 0.0);
  const PointCloud cloud = fuse_frames(sim.capture());
  const int n = 128;
  const double cell = 0.6 / n;
  std::vector<int> hits(n * n, 0);
  for (const auto& p : cloud.p_W) {
    const int row = static_cast<int>(std::floor((p.x() - (0.45 - 0.3)) / cell));
    const int col = static_cast<int>(std::floor((p.y() - (0.0 - 0.3)) / cell));
    if (row >= 0 && row < n && col >= 0 && col < n) ++hits[row * n + col];
  }
  int empty = 0;
  for (int h : hits) empty += h == 0;
  EXPECT_EQ(empty, 0);
}

TEST(DepthCamera, RenderIsDeterministic) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.5, 0.0, 0.025}, 0.4);
  const auto a = sim.capture();
  const auto b = sim.capture();
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].depth_m, b[0].depth_m);
  EXPECT_EQ(a[1].segments, b[1].segments);
}

}  // namespace
}  // namespace seil
