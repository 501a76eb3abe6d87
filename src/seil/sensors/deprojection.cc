#include "seil/sensors/deprojection.h"

#include <algorithm>
#include <cmath>

namespace seil::sensors {

Deprojector::Deprojector(const CameraCalibration& camera, const Eigen::Isometry3d& X_WB)
    : camera_(camera), X_WC_(X_WB * camera.pose_BC()), scale_(static_cast<float>(camera.depth_scale_m)) {
  const CameraIntrinsics K = camera.intrinsics();
  x_.resize(camera.width);
  y_.resize(camera.height);
  for (int col = 0; col < camera.width; ++col) x_[col] = static_cast<float>((col + 0.5 - K.cx) / K.fx);
  for (int row = 0; row < camera.height; ++row) y_[row] = static_cast<float>((row + 0.5 - K.cy) / K.fy);
  const auto units = [&](double m) { return std::clamp(m / camera.depth_scale_m, 0.0, 65535.0); };
  min_units_ = static_cast<std::uint16_t>(std::max(1.0, std::ceil(units(camera.depth_range_m[0]))));
  max_units_ = static_cast<std::uint16_t>(std::floor(units(camera.depth_range_m[1])));
}

Eigen::Vector3d Deprojector::p_W(int row, int col, std::uint16_t units) const {
  const double z = units * camera_.depth_scale_m;
  const CameraIntrinsics K = camera_.intrinsics();
  CameraFrame frame;
  frame.K = K;
  return X_WC_ * frame.p_C(row, col, z);
}

}  // namespace seil::sensors
