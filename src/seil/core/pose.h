#pragma once
// Gripper pose in the world frame W: (x, y, z) is the fingertip centre (the point midway
// between the finger tips) in metres, yaw the rotation about +z in radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace seil {

struct Pose {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;

  Eigen::Vector3d position() const { return {x, y, z}; }
  // X_WG: the gripper frame G in the world.
  Eigen::Isometry3d transform() const;
};

// Why a 4 x 4 matrix (X[4 * row + col], row-major, as numpy and JSON files write it) is not a
// rigid transform, or "" when it is one: finite, last row (0, 0, 0, 1), rotation orthonormal and
// right-handed. A scaled or mirrored "pose" would bend every cloud fused through it.
std::string rigid_transform_problem(const Eigen::Matrix4d& X);
// The matrix of 16 row-major values.
Eigen::Matrix4d matrix_of_row_major(const double* values);

// Wraps an angle into [-pi, pi).
double wrap_angle(double radians);

// Axis-aligned box of allowed gripper positions (metres, world frame).
struct Workspace {
  Eigen::Vector3d lo{0.25, -0.2, 0.01};
  Eigen::Vector3d hi{0.65, 0.2, 0.25};

  Eigen::Vector3d clip(const Eigen::Vector3d& p_W) const { return p_W.cwiseMax(lo).cwiseMin(hi); }
  bool contains(const Eigen::Vector3d& p_W) const {
    return (p_W.array() >= lo.array()).all() && (p_W.array() <= hi.array()).all();
  }
};

// The start pose of every episode: (0.45, 0, 0.2), yaw 0 (the gripper is open).
inline Pose start_pose() { return Pose{0.45, 0.0, 0.2, 0.0}; }

}  // namespace seil
