#pragma once
// A calibrated camera's depth image -> points in the world frame W. The per-pixel ray
// directions are computed once per camera, so a step costs one multiply-add per coordinate.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "seil/core/depth_image.h"
#include "seil/sensors/calibration.h"

namespace seil::sensors {

class Deprojector {
 public:
  // X_WB: seil's world frame in the base frame's terms (WorkspaceCalibration::X_WB).
  Deprojector(const CameraCalibration& camera, const Eigen::Isometry3d& X_WB);

  const CameraCalibration& camera() const { return camera_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }

  // The point pixel (row, col) sees at `units` of depth (the camera's depth scale), in W.
  Eigen::Vector3d p_W(int row, int col, std::uint16_t units) const;

  // Appends to `out` every pixel's point whose depth is a return within the camera's range
  // (not 0, not beyond) and for which keep(p_W) holds. `image` must have the camera's size.
  template <class Keep>
  void deproject(const DepthImage& image, Keep&& keep, std::vector<Eigen::Vector3f>* out) const {
    const Eigen::Matrix3f R = X_WC_.rotation().cast<float>();
    const Eigen::Vector3f t = X_WC_.translation().cast<float>();
    for (int row = 0; row < camera_.height; ++row) {
      const std::uint16_t* depth = image.units.data() + static_cast<std::size_t>(row) * camera_.width;
      // Each row's rays lie in one plane: p_W = t + z * (R * ray) with ray = (x[col], y[row], 1).
      const Eigen::Vector3f row_base = R.col(1) * y_[row] + R.col(2);
      for (int col = 0; col < camera_.width; ++col) {
        const std::uint16_t units = depth[col];
        if (units < min_units_ || units > max_units_) continue;
        const float z = units * scale_;
        const Eigen::Vector3f p = t + z * (row_base + R.col(0) * x_[col]);
        if (keep(p)) out->push_back(p);
      }
    }
  }

 private:
  CameraCalibration camera_;
  Eigen::Isometry3d X_WC_;
  std::vector<float> x_, y_;  // per column / row: the ray's x / y at unit depth
  float scale_;
  std::uint16_t min_units_, max_units_;  // the range, in depth units; min_units_ >= 1
};

}  // namespace seil::sensors
