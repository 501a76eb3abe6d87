#pragma once
// Depth images of a known scene (a table plane and boxes), as calibrated cameras would see
// it: the ground truth of the fusion tests and the realistic input of `seil bench`'s
// real_observation_ms, without a camera.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "seil/core/depth_image.h"
#include "seil/sensors/calibration.h"
#include "seil/sensors/deprojection.h"

namespace seil::sensors {

struct SyntheticScene {
  double table_z_W = 0.0;                  // the table plane, world frame
  std::vector<Eigen::AlignedBox3d> boxes;  // world frame
  double noise_std_m = 0.0;                // Gaussian noise along each ray
  double flying_pixels = 0.0;              // fraction of pixels given a random depth (outliers)
  std::uint64_t seed = 0;
};

// A camera at eye_B looking at target_B (base frame), image +y down, vertical field of view in
// degrees, pixel-centre principal point; X_BC rigid.
CameraCalibration look_at_camera(const std::string& name, int width, int height, double fovy_deg,
                                 const Eigen::Vector3d& eye_B, const Eigen::Vector3d& target_B,
                                 double depth_scale_m = 0.001);

// What `camera` (its X_WC) sees of the scene: the nearest hit along each pixel's ray, quantised
// to the camera's depth scale; 0 where the ray hits nothing within the camera's range.
DepthImage render_depth(const SyntheticScene& scene, const Deprojector& camera);

}  // namespace seil::sensors
