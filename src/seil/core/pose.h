#pragma once
// Gripper pose in the world frame W: (x, y, z) is the fingertip centre (the point midway
// between the finger tips) in metres, yaw the rotation about +z in radians.
#include <Eigen/Core>
#include <Eigen/Geometry>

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
