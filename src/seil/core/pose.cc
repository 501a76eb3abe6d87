#include "seil/core/pose.h"

#include <cmath>

namespace seil {

Eigen::Isometry3d Pose::transform() const {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translate(position());
  X_WG.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return X_WG;
}

std::string rigid_transform_problem(const Eigen::Matrix4d& X) {
  if (!X.allFinite()) return "expected finite numbers, got a NaN or an infinity";
  if (X.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    return "last row must be (0, 0, 0, 1), got (" + std::to_string(X(3, 0)) + ", " + std::to_string(X(3, 1)) + ", " +
           std::to_string(X(3, 2)) + ", " + std::to_string(X(3, 3)) + ")";
  }
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6) {
    return "not a rigid transform: its rotation part is not orthonormal (R^T R differs from I by " +
           std::to_string(off) + ")";
  }
  if (R.determinant() < 0.0) return "not a rigid transform: its rotation part is a reflection (determinant -1)";
  return "";
}

Eigen::Matrix4d matrix_of_row_major(const double* values) {
  Eigen::Matrix4d X;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) X(r, c) = values[4 * r + c];
  }
  return X;
}

double wrap_angle(double radians) {
  double wrapped = std::fmod(radians + M_PI, 2.0 * M_PI);
  if (wrapped < 0.0) wrapped += 2.0 * M_PI;
  return wrapped - M_PI;
}

}  // namespace seil
