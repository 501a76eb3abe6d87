#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "seil/core/d4.h"
#include "seil/core/error.h"
#include "seil/core/rng.h"
#include "seil/obs/projection.h"

namespace seil {
namespace {

RobotState gripper_at(double x, double y, double z, double yaw, double opening = 1.0, bool holding = false) {
  return RobotState{Pose{x, y, z, yaw}, opening, holding};
}

// A sparse random scene: a floor with gaps and some blocks, so that hole filling and the
// highest-point rule both matter.
PointCloud random_scene(const Pose& g, std::uint64_t seed) {
  Rng rng(seed);
  PointCloud cloud;
  for (int i = 0; i < 6000; ++i) {
    const double x = g.x + rng.uniform(-0.33, 0.33), y = g.y + rng.uniform(-0.33, 0.33);
    const double z = rng.uniform() < 0.7 ? 0.0 : rng.uniform(0.0, 0.12);
    cloud.push_back(Eigen::Vector3f(x, y, z), kSegmentTable);
  }
  return cloud;
}

// The scene moved by g about the gripper.
PointCloud transform_cloud(const PointCloud& cloud, const Pose& pivot, const D4Element& g) {
  PointCloud out = cloud;
  for (auto& p : out.p_W) {
    const auto [x, y] = g.apply(static_cast<double>(p.x()) - pivot.x, static_cast<double>(p.y()) - pivot.y);
    p.x() = static_cast<float>(pivot.x + x);
    p.y() = static_cast<float>(pivot.y + y);
  }
  return out;
}

TEST(Projection, EveryD4ElementMapsTheImageExactly) {
  // The pivot is on a float grid so that moving points about it is exact in float.
  const RobotState robot = gripper_at(0.4375, 0.0625, 0.15, 0.3, 0.7, true);
  const PointCloud cloud = random_scene(robot.pose, 1);
  const ObservationImage base = obs::project(cloud, robot);
  ASSERT_EQ(base.size, 128);
  EXPECT_EQ(base.holding, 1.0f);
  for (const D4Element& g : D4Element::all()) {
    RobotState moved = robot;
    moved.pose.yaw = g.apply_yaw(robot.pose.yaw);
    const ObservationImage image = obs::project(transform_cloud(cloud, robot.pose, g), moved);
    const std::vector<float> expected = g.apply_image(base.depth_m, base.size);
    int differ = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) differ += image.depth_m[i] != expected[i];
    EXPECT_EQ(differ, 0) << "rotations " << g.rotations << " reflect " << g.reflect;
    // The scene has no symmetry of its own: each element really moves the image.
    if (g.rotations != 0 || g.reflect) {
      EXPECT_NE(expected, base.depth_m);
    }
  }
}

TEST(Projection, RotatedImageModeIsInvariantToTheGrippersYaw) {
  obs::ObservationConfig config;
  config.rotate_with_yaw = true;
  const RobotState robot = gripper_at(0.4375, 0.0625, 0.15, 0.0);
  const PointCloud cloud = random_scene(robot.pose, 2);
  const ObservationImage base = obs::project(cloud, robot, config);
  // Turning scene and gripper together by 90 degrees leaves a yaw-aligned image unchanged.
  const D4Element quarter{1, false};
  RobotState turned = robot;
  turned.pose.yaw = quarter.apply_yaw(0.0);
  const ObservationImage image = obs::project(transform_cloud(cloud, robot.pose, quarter), turned, config);
  int differ = 0;
  for (std::size_t i = 0; i < image.depth_m.size(); ++i) differ += std::abs(image.depth_m[i] - base.depth_m[i]) > 1e-6f;
  EXPECT_LE(differ, 2);  // cos(pi/2) is not exactly 0: a point on a pixel border may move
}

TEST(Projection, FloorAndBoxGiveExpectedDepthsAndFootprint) {
  const RobotState robot = gripper_at(0.45, 0.0, 0.2, 0.0);
  PointCloud cloud;
  for (double x = 0.14; x <= 0.76; x += 0.002)
    for (double y = -0.31; y <= 0.31; y += 0.002) cloud.push_back(Eigen::Vector3f(x, y, 0.0f), kSegmentTable);
  // A box top at 4 cm covering x in [0.50, 0.55], y in [0.05, 0.10].
  for (double x = 0.5005; x < 0.55; x += 0.001)
    for (double y = 0.0505; y < 0.10; y += 0.001) cloud.push_back(Eigen::Vector3f(x, y, 0.04f), kSegmentObject0);
  obs::ObservationConfig config;
  config.draw_fingers = false;
  const ObservationImage image = obs::project(cloud, robot, config);
  const double px = config.pixel_m();
  int box = 0;
  for (int r = 0; r < 128; ++r) {
    for (int c = 0; c < 128; ++c) {
      const double x = 0.45 + (r + 0.5 - 64) * px, y = (c + 0.5 - 64) * px;
      const bool inside = x > 0.5 + px && x < 0.55 - px && y > 0.05 + px && y < 0.10 - px;
      const bool outside = x < 0.5 - px || x > 0.55 + px || y < 0.05 - px || y > 0.10 + px;
      if (inside) {
        EXPECT_NEAR(image.at(r, c), 0.16f, 1e-6f) << r << "," << c;
      }
      if (outside) {
        EXPECT_NEAR(image.at(r, c), 0.2f, 1e-6f) << r << "," << c;
      }
      box += std::abs(image.at(r, c) - 0.16f) < 1e-6f;
    }
  }
  // 5 cm / 4.6875 mm = 10.7 pixels per side.
  EXPECT_GE(box, 10 * 10);
  EXPECT_LE(box, 12 * 12);
}

TEST(Projection, PointsAboveTheFingertipsAreCropped) {
  const RobotState robot = gripper_at(0.45, 0.0, 0.1, 0.0);
  PointCloud cloud;
  cloud.push_back(Eigen::Vector3f(0.45f, 0.0f, 0.0f), kSegmentTable);
  cloud.push_back(Eigen::Vector3f(0.451f, 0.001f, 0.095f), kSegmentObject0);  // above z_g - 0.01
  obs::ObservationConfig config;
  config.draw_fingers = false;
  const ObservationImage image = obs::project(cloud, robot, config);
  for (float d : image.depth_m) EXPECT_FLOAT_EQ(d, 0.1f);
}

TEST(Projection, EmptyCloudNaNAndOutsidePoints) {
  const RobotState robot = gripper_at(0.45, 0.0, 0.2, 0.0);
  EXPECT_THROW(obs::project(PointCloud{}, robot), Error);
  PointCloud only_outside;
  only_outside.push_back(Eigen::Vector3f(1.5f, 0.0f, 0.0f), kSegmentTable);  // beyond the 0.3 m half extent
  only_outside.push_back(Eigen::Vector3f(NAN, 0.0f, 0.0f), kSegmentTable);
  EXPECT_THROW(obs::project(only_outside, robot), Error);

  PointCloud cloud = only_outside;
  cloud.push_back(Eigen::Vector3f(0.40f, 0.02f, 0.03f), kSegmentObject0);
  cloud.push_back(Eigen::Vector3f(0.45f, NAN, 1.0f), kSegmentObject0);
  cloud.push_back(Eigen::Vector3f(0.45f, 0.0f, std::numeric_limits<float>::infinity()), kSegmentObject0);
  obs::ObservationConfig config;
  config.draw_fingers = false;
  const ObservationImage image = obs::project(cloud, robot, config);
  // One valid point: hole filling spreads it over the whole image; nothing else leaks in.
  for (float d : image.depth_m) EXPECT_NEAR(d, 0.17f, 1e-6f);
}

TEST(HoleFilling, NearestPixelWinsAndTiesTakeTheHigherSurface) {
  const int n = 8;
  std::vector<float> image(n * n, 0.0f);
  std::vector<unsigned char> empty(n * n, 1);
  auto set = [&](int r, int c, float v) { image[r * n + c] = v, empty[r * n + c] = 0; };
  set(0, 0, 0.5f);
  set(0, 4, 0.3f);
  set(7, 7, 0.9f);
  obs::fill_holes(&image, &empty, n);
  EXPECT_FLOAT_EQ(image[0 * n + 1], 0.5f);
  EXPECT_FLOAT_EQ(image[0 * n + 2], 0.3f);  // equidistant from (0,0) and (0,4): the smaller depth
  EXPECT_FLOAT_EQ(image[6 * n + 6], 0.9f);
  EXPECT_FLOAT_EQ(image[3 * n + 2], 0.3f);  // (0,4): 9 + 4 = 13 beats (0,0): 9 + 4 = 13 tie -> 0.3
  for (unsigned char e : empty) EXPECT_EQ(e, 0);
  std::vector<float> none(4, 0.0f);
  std::vector<unsigned char> all_empty(4, 1);
  EXPECT_THROW(obs::fill_holes(&none, &all_empty, 2), Error);
}

TEST(Fingers, DrawnAtDepthZeroAtTheOpeningAndYaw) {
  const RobotState open = gripper_at(0.45, 0.0, 0.2, 0.0, 1.0);
  PointCloud floor;
  floor.push_back(Eigen::Vector3f(0.45f, 0.0f, 0.0f), kSegmentTable);
  const ObservationImage image = obs::project(floor, open);
  // Pads 1 cm x 2 cm at x = +-(4.5 .. 5.5) cm: rows 64 + 9..11 and 64 - 12..-10, 4 columns.
  int zeros = 0;
  for (int r = 0; r < 128; ++r)
    for (int c = 0; c < 128; ++c)
      if (image.at(r, c) == 0.0f) {
        ++zeros;
        EXPECT_GE(std::abs(r + 0.5 - 64) * 0.0046875, 0.045 - 0.0047);
        EXPECT_LE(std::abs(c + 0.5 - 64) * 0.0046875, 0.01);
      }
  EXPECT_EQ(zeros, 2 * 2 * 4);
  // At yaw pi/2 the fingers separate along the columns.
  const ObservationImage turned = obs::project(floor, gripper_at(0.45, 0.0, 0.2, M_PI / 2, 1.0));
  EXPECT_EQ(turned.at(64 - 2, 64 + 10), 0.0f);
  EXPECT_NE(turned.at(64 + 10, 64), 0.0f);
  // Closed: the pads meet at the centre.
  const ObservationImage closed = obs::project(floor, gripper_at(0.45, 0.0, 0.2, 0.0, 0.0));
  EXPECT_EQ(closed.at(64, 64), 0.0f);
  EXPECT_EQ(closed.at(63, 63), 0.0f);
}

}  // namespace
}  // namespace seil
