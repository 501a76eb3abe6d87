#include <gtest/gtest.h>

#include "seil/core/camera_frame.h"

namespace seil {
namespace {

CameraFrame looking_down(double height) {
  CameraFrame f;
  f.name = "down";
  f.K = CameraIntrinsics{4, 4, 2.0, 2.0, 2.0, 2.0};
  // Optical z along world -z; image x along world +x, image y along world -y.
  Eigen::Matrix3d R_WC;
  R_WC << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  f.X_WC.linear() = R_WC;
  f.X_WC.translation() = Eigen::Vector3d(0.5, 0.0, height);
  f.depth_m.assign(16, static_cast<float>(height));
  f.segments.assign(16, kSegmentTable);
  return f;
}

TEST(CameraFrame, UnprojectsPixelCentres) {
  const CameraFrame f = looking_down(1.0);
  // Pixel (row 2, col 3): centre at (3.5, 2.5): x_C = (3.5 - 2) / 2 = 0.75, y_C = 0.25.
  const Eigen::Vector3d p_C = f.p_C(2, 3, 1.0);
  EXPECT_DOUBLE_EQ(p_C.x(), 0.75);
  EXPECT_DOUBLE_EQ(p_C.y(), 0.25);
  const PointCloud cloud = fuse_frames({f});
  ASSERT_EQ(cloud.size(), 16u);
  const Eigen::Vector3f p_W = cloud.p_W[2 * 4 + 3];
  EXPECT_NEAR(p_W.x(), 0.5 + 0.75, 1e-6);
  EXPECT_NEAR(p_W.y(), -0.25, 1e-6);
  EXPECT_NEAR(p_W.z(), 0.0, 1e-6);
}

TEST(CameraFrame, FusionDropsGripperNoReturnAndHighPoints) {
  CameraFrame f = looking_down(1.0);
  f.segments[0] = kSegmentGripper;
  f.depth_m[1] = 0.0f;
  f.segments[1] = kSegmentNone;
  f.depth_m[2] = 0.5f;  // a point at z = 0.5, above the 0.25 m crop
  f.segments[3] = kSegmentObject0;
  const PointCloud cloud = fuse_frames({f, looking_down(2.0)});
  EXPECT_EQ(cloud.size(), 13u + 16u);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_NE(cloud.segments[i], kSegmentGripper);
    EXPECT_LE(cloud.p_W[i].z(), 0.25f);
  }
  EXPECT_EQ(cloud.segments[0], kSegmentObject0);
  FusionOptions keep;
  keep.drop_gripper = false;
  EXPECT_EQ(fuse_frames({f}, keep).size(), 14u);
}

}  // namespace
}  // namespace seil
