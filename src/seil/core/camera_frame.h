#pragma once
// One depth camera image with its calibration: what a real RGB-D sensor delivers and what
// a demonstration file stores. Unprojecting frames and fusing them gives the PointCloud.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "seil/core/point_cloud.h"
#include "seil/core/segment.h"

namespace seil {

// Pinhole intrinsics in pixels; pixel (row, col) has its centre at (col + 0.5, row + 0.5).
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0;  // focal lengths, pixels
  double cx = 0.0, cy = 0.0;  // principal point, pixels
};

struct CameraFrame {
  std::string name;
  CameraIntrinsics K;
  // X_WC: camera frame C in the world. C follows the optical convention: +z along the
  // viewing direction, +x to the image's right (columns), +y down (rows).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;          // z-depth along C's +z, metres; 0 = no return. Row-major.
  std::vector<SegmentLabel> segments;  // per pixel, row-major

  // The point seen by pixel (row, col) at depth depth_m, in the camera frame.
  Eigen::Vector3d p_C(int row, int col, double depth) const;
};

struct FusionOptions {
  bool drop_gripper = true;    // remove the robot by its segment label
  double max_height_m = 0.25;  // points above this are dropped (the reference's crop of the scene)
};

// Unprojects every pixel with a return and concatenates the frames (in order).
PointCloud fuse_frames(const std::vector<CameraFrame>& frames, const FusionOptions& options = {});

}  // namespace seil
