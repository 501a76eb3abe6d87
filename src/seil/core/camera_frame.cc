#include "seil/core/camera_frame.h"

#include "seil/core/episode.h"

namespace seil {

Eigen::Vector3d CameraFrame::p_C(int row, int col, double depth) const {
  return {(col + 0.5 - K.cx) / K.fx * depth, (row + 0.5 - K.cy) / K.fy * depth, depth};
}

PointCloud fuse_frames(const std::vector<CameraFrame>& frames, const FusionOptions& options) {
  PointCloud cloud;
  std::size_t total = 0;
  for (const auto& f : frames) total += f.depth_m.size();
  cloud.reserve(total);
  for (const auto& f : frames) {
    const Eigen::Matrix3d R_WC = f.X_WC.rotation();
    const Eigen::Vector3d p_WC = f.X_WC.translation();
    // Per column, the ray direction scaled to unit z-depth, so p_C = depth * ray.
    for (int row = 0; row < f.K.height; ++row) {
      const double y = (row + 0.5 - f.K.cy) / f.K.fy;
      for (int col = 0; col < f.K.width; ++col) {
        const std::size_t i = static_cast<std::size_t>(row) * f.K.width + col;
        const float depth = f.depth_m[i];
        const SegmentLabel label = f.segments[i];
        if (depth <= 0.0f || label == kSegmentNone) continue;
        if (options.drop_gripper && label == kSegmentGripper) continue;
        const double x = (col + 0.5 - f.K.cx) / f.K.fx;
        const Eigen::Vector3d p_W = p_WC + R_WC * Eigen::Vector3d(x * depth, y * depth, depth);
        if (p_W.z() > options.max_height_m) continue;
        cloud.push_back(p_W.cast<float>(), label);
      }
    }
  }
  return cloud;
}

PointCloud state_cloud(const Observation& observation, const FusionOptions& options) {
  return observation.cloud.empty() ? fuse_frames(observation.frames, options) : observation.cloud;
}

}  // namespace seil
