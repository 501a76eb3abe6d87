#pragma once
// The parallel-jaw gripper's physical dimensions, in its frame G (origin at the fingertip
// centre, fingers separating along G's x axis, z up). The simulator builds the gripper
// from them; the projection draws its fingers and Transition Simulation tests its finger
// volumes against the cloud with the same numbers.
#include <Eigen/Core>

namespace seil {

struct GripperGeometry {
  static constexpr double kMaxFingerTravel_m = 0.045;   // per finger: 0.09 m opening when open
  static constexpr double kPadHalfThickness_m = 0.005;  // along G's x
  static constexpr double kPadHalfWidth_m = 0.01;       // along G's y
  static constexpr double kPadHalfLength_m = 0.03;      // along G's z: pads reach 0.06 m above the tips
  // The palm the fingers hang from: a box right above the pads.
  static constexpr double kPalmHalfX_m = 0.06;
  static constexpr double kPalmHalfY_m = 0.015;
  static constexpr double kPalmHalfZ_m = 0.01;
  static constexpr double kPalmCentreZ_m = 2 * kPadHalfLength_m + kPalmHalfZ_m;

  // Centre of finger pad `side` (0: +x, 1: -x) in G for an open ratio in [0, 1].
  static Eigen::Vector3d pad_centre_G(int side, double open_ratio) {
    const double sign = side == 0 ? 1.0 : -1.0;
    return {sign * (open_ratio * kMaxFingerTravel_m + kPadHalfThickness_m), 0.0, kPadHalfLength_m};
  }
  static Eigen::Vector3d pad_half_size() { return {kPadHalfThickness_m, kPadHalfWidth_m, kPadHalfLength_m}; }
  static Eigen::Vector3d palm_centre_G() { return {0.0, 0.0, kPalmCentreZ_m}; }
  static Eigen::Vector3d palm_half_size() { return {kPalmHalfX_m, kPalmHalfY_m, kPalmHalfZ_m}; }
};

}  // namespace seil
