#include <gtest/gtest.h>

#include "seil/sensors/deprojection.h"

namespace seil {
namespace {

// A camera 1 m above the table looking straight down, small enough to check by hand.
sensors::CameraCalibration down_camera() {
  sensors::CameraCalibration c;
  c.name = "down";
  c.width = 4;
  c.height = 3;
  c.fx = 2.0;
  c.fy = 4.0;
  c.cx = 1.0;  // OpenCV: pixel centres at integers
  c.cy = 1.0;
  c.depth_scale_m = 0.001;
  // C's x = B's x, C's y = B's -y, C's z = B's -z, at (0.1, 0.2, 1.0).
  c.X_BC = {1, 0, 0, 0.1, 0, -1, 0, 0.2, 0, 0, -1, 1.0, 0, 0, 0, 1};
  return c;
}

TEST(Deprojection, MatchesAHandComputedPoint) {
  const Eigen::Isometry3d X_WB(Eigen::Translation3d(0.35, -0.2, 0.0));
  const sensors::Deprojector d(down_camera(), X_WB);
  // Pixel (row 2, col 3) at 800 units = 0.8 m: x_C = (3 - 1) / 2 * 0.8 = 0.8, y_C = (2 - 1) / 4 * 0.8 = 0.2.
  // In B: (0.1 + 0.8, 0.2 - 0.2, 1.0 - 0.8) = (0.9, 0.0, 0.2); in W add (0.35, -0.2, 0).
  const Eigen::Vector3d p = d.p_W(2, 3, 800);
  EXPECT_NEAR(p.x(), 1.25, 1e-12);
  EXPECT_NEAR(p.y(), -0.2, 1e-12);
  EXPECT_NEAR(p.z(), 0.2, 1e-12);

  DepthImage image{4, 3, std::vector<std::uint16_t>(12, 0)};
  image.units[2 * 4 + 3] = 800;
  image.units[0] = 50;     // nearer than the 0.1 m range: dropped
  image.units[1] = 65000;  // beyond 3 m: dropped
  std::vector<Eigen::Vector3f> points;
  d.deproject(
      image, [](const Eigen::Vector3f&) { return true; }, &points);
  ASSERT_EQ(points.size(), 1u);  // zeros (no return) and out-of-range depth dropped
  EXPECT_LT((points[0].cast<double>() - p).norm(), 1e-6);
}

TEST(Deprojection, KeepsOnlyWhatTheFilterKeeps) {
  const sensors::Deprojector d(down_camera(), Eigen::Isometry3d::Identity());
  DepthImage image{4, 3, std::vector<std::uint16_t>(12, 1000)};
  std::vector<Eigen::Vector3f> points;
  // At 1 m, columns 0..3 see x_B = -0.4, 0.1, 0.6, 1.1: two columns of three rows pass.
  d.deproject(
      image, [](const Eigen::Vector3f& p) { return p.x() > 0.3f; }, &points);
  EXPECT_EQ(points.size(), 6u);
  for (const auto& p : points) EXPECT_NEAR(p.z(), 0.0, 1e-6);
}

}  // namespace
}  // namespace seil
