#pragma once
// A simulated pinhole depth camera with per-pixel segmentation. It ray-casts one ray per
// pixel centre against MuJoCo's geoms (mju_rayGeom), culling each geom to the pixels its
// bounding sphere can cover: a fraction of the cost of mj_ray per pixel, deterministic,
// and no OpenGL context needed (docs/performance.md has the comparison).
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "seil/core/camera_frame.h"

namespace seil::sim {

struct DepthCameraConfig {
  std::string name = "camera";
  Eigen::Vector3d eye_W{0.45, 0.5, 1.0};
  Eigen::Vector3d target_W{0.45, 0.0, 0.0};
  Eigen::Vector3d up_W{0.0, 0.0, 1.0};
  double fovy_deg = 35.56;  // square field of view, as the reference's cameras
  int resolution = 256;     // square images, pixels
  double near_m = 0.1;
  double far_m = 3.118;
};

class DepthCamera {
 public:
  explicit DepthCamera(const DepthCameraConfig& config);

  const DepthCameraConfig& config() const { return config_; }
  const CameraIntrinsics& intrinsics() const { return K_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }

  // Renders the scene in `data`. geom_labels[g] is the segment label of geom g;
  // kSegmentNone hides the geom.
  CameraFrame render(const mjModel* model, const mjData* data, const std::vector<SegmentLabel>& geom_labels) const;

 private:
  DepthCameraConfig config_;
  CameraIntrinsics K_;
  Eigen::Isometry3d X_WC_;
  std::vector<Eigen::Vector3d> ray_W_;  // per pixel, world direction scaled to unit z-depth
};

}  // namespace seil::sim
