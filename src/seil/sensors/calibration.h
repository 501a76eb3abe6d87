#pragma once
// The two files that describe a real robot's sensing (docs/robot.md has both formats):
//
//   cameras.json    per camera: name, image size, pinhole intrinsics, depth scale, X_BC
//   workspace.json  the crop box and the table height in the robot's base frame B, the
//                   synthetic floor, and the filters' settings
//
// seil works in its world frame W (DESIGN.md: table top at z = 0, the workspace centred at
// x = 0.45, y = 0), which simulation, Transition Simulation and training share. W is B
// translated: X_WB moves the crop box's centre to (0.45, 0) and the table top to z = 0, so a
// policy trained in simulation and one trained on a robot see the same frame. Every reader throws
// seil::Error "FILE: field 'F': what is wrong" naming the first bad field.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "seil/core/camera_frame.h"
#include "seil/data/json_fields.h"

namespace seil::sensors {

struct CameraCalibration {
  std::string name;
  int width = 0, height = 0;  // pixels
  // Pinhole intrinsics in pixels, as OpenCV and librealsense report them: the centre of pixel
  // (row, col) is at (col, row).
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double depth_scale_m = 0.001;                 // metres per depth unit (0.001: millimetre PNGs)
  std::vector<double> depth_range_m{0.1, 3.0};  // returns outside [near, far] are dropped
  std::vector<double> X_BC;  // camera frame C (optical: +z ahead, +x right, +y down) in B; 16 values, row-major

  // seil's convention (camera_frame.h: pixel centres at + 0.5).
  CameraIntrinsics intrinsics() const;
  Eigen::Isometry3d pose_BC() const;
};
template <class F>
void fields(CameraCalibration& c, F&& f) {
  f("name", c.name);
  f("width", c.width);
  f("height", c.height);
  f("fx", c.fx);
  f("fy", c.fy);
  f("cx", c.cx);
  f("cy", c.cy);
  f("depth_scale_m", c.depth_scale_m);
  f("depth_range_m", c.depth_range_m);
  f("X_BC", c.X_BC);
}
SEIL_JSON_FIELDS(CameraCalibration)

struct CameraSet {
  std::vector<CameraCalibration> cameras;
};
template <class F>
void fields(CameraSet& s, F&& f) {
  f("cameras", s.cameras);
}
SEIL_JSON_FIELDS(CameraSet)

// An axis-aligned box, each axis [lo, hi] in metres.
struct CropBox {
  std::vector<double> x, y, z;
};
template <class F>
void fields(CropBox& b, F&& f) {
  f("x", b.x);
  f("y", b.y);
  f("z", b.z);
}

// The reference's synthetic floor: a grid of points `below_table_m` under the table top, from
// the crop box's edge out to `margin_m` beyond it, so that the image has a floor where the table
// ends instead of the table's edge smeared outwards by hole filling.
struct FloorFill {
  bool enabled = true;
  double below_table_m = 0.02;
  double margin_m = 0.2;
  double spacing_m = 0.004;  // finer than the default observation's 4.7 mm pixel
};
template <class F>
void fields(FloorFill& s, F&& f) {
  f("enabled", s.enabled);
  f("below_table_m", s.below_table_m);
  f("margin_m", s.margin_m);
  f("spacing_m", s.spacing_m);
}

// Without segmentation the robot is removed by geometry (robot_removal.h).
struct RobotRemovalSettings {
  double min_height_m = 0.05;  // above the table, points below this height are never height-cropped
  double margin_m = 0.01;      // grown around the gripper's finger and palm boxes
};
template <class F>
void fields(RobotRemovalSettings& s, F&& f) {
  f("min_height_m", s.min_height_m);
  f("margin_m", s.margin_m);
}

// Statistical outlier removal (outlier_removal.h), the reference's 50 neighbours and 2 sigma.
struct OutlierSettings {
  int neighbours = 50;
  double std_ratio = 2.0;
};
template <class F>
void fields(OutlierSettings& s, F&& f) {
  f("neighbours", s.neighbours);
  f("std_ratio", s.std_ratio);
}

struct WorkspaceCalibration {
  CropBox crop;               // base frame B
  double table_height = 0.0;  // z of the table top in B
  FloorFill floor;
  RobotRemovalSettings robot_removal;
  OutlierSettings outliers;
  double voxel_m = 0.002;  // one point per voxel before outlier removal (0: keep every point)

  // The crop box in B as lo / hi corners.
  Eigen::Vector3d crop_lo_B() const { return {crop.x[0], crop.y[0], crop.z[0]}; }
  Eigen::Vector3d crop_hi_B() const { return {crop.x[1], crop.y[1], crop.z[1]}; }
  // seil's world frame in B's terms (see the top of this file): a translation.
  Eigen::Isometry3d X_WB() const;
};
template <class F>
void fields(WorkspaceCalibration& s, F&& f) {
  f("crop", s.crop);
  f("table_height", s.table_height);
  f("floor", s.floor);
  f("robot_removal", s.robot_removal);
  f("outliers", s.outliers);
  f("voxel_m", s.voxel_m);
}
SEIL_JSON_FIELDS(WorkspaceCalibration)

// Parses and checks (`source` names the file in messages). The camera names are unique, the
// sizes positive, the focal lengths positive, X_BC rigid, the ranges ordered.
CameraSet parse_cameras(const nlohmann::json& j, const std::string& source);
CameraSet read_cameras_file(const std::string& path);
WorkspaceCalibration parse_workspace(const nlohmann::json& j, const std::string& source);
WorkspaceCalibration read_workspace_file(const std::string& path);

}  // namespace seil::sensors
