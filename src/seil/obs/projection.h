#pragma once
// The projection Pi(C, p): a fused point cloud and the robot state become the policy's
// observation image (core/observation_image.h). Exactly D4-equivariant: rotating the cloud
// and the gripper by 90 degrees about the gripper, or mirroring them, rot90s or flips the
// image exactly (pixel centres sit symmetrically about the gripper, hole filling breaks
// ties by value, never by scan order).
#include "seil/core/episode.h"
#include "seil/core/observation_image.h"
#include "seil/core/point_cloud.h"

namespace seil::obs {

struct ObservationConfig {
  int size_px = 128;
  double extent_m = 0.6;           // side of the square, metres (4.6875 mm pixels by default)
  bool rotate_with_yaw = false;    // true: image axes follow the gripper's yaw (the reference: false)
  double crop_above_tip_m = 0.01;  // drop points with z > max(z_g - crop_above_tip_m, crop_min_m)
  double crop_min_m = 0.05;
  bool draw_fingers = true;

  double pixel_m() const { return extent_m / size_px; }
};

// Pixel (row, col) of a point given relative to the gripper in image axes (metres),
// or false when it falls outside the image.
bool pixel_of(const ObservationConfig& config, double u_m, double v_m, int* row, int* col);

// Builds the observation. Non-finite points and points outside the square are dropped;
// throws seil::Error if no point is left to see (an empty or fully cropped cloud).
ObservationImage project(const PointCloud& cloud, const RobotState& robot, const ObservationConfig& config = {});

// Sets every empty pixel (marked by `empty`) to the value of its nearest filled pixel in
// Euclidean distance; among equally near ones, the smallest value (the highest surface).
// Throws if no pixel is filled.
void fill_holes(std::vector<float>* image, std::vector<unsigned char>* empty, int size);

// Marks, at depth 0, the footprints of the two finger pads for the given open ratio and
// yaw (radians, in image axes).
void draw_fingers(ObservationImage* image, const ObservationConfig& config, double open_ratio, double yaw);

}  // namespace seil::obs
