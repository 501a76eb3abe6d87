#include "seil/core/pose.h"

#include <cmath>

namespace seil {

Eigen::Isometry3d Pose::transform() const {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translate(position());
  X_WG.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return X_WG;
}

double wrap_angle(double radians) {
  double wrapped = std::fmod(radians + M_PI, 2.0 * M_PI);
  if (wrapped < 0.0) wrapped += 2.0 * M_PI;
  return wrapped - M_PI;
}

}  // namespace seil
