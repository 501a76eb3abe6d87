#pragma once
// What a closed gripper holds, found in the fused cloud, so that Transition Simulation can
// move it with the gripper (the extension the paper names: "placing transitions while
// holding objects"). The held object is the set of points connected, through occupied
// 1 cm voxels, to the points between the fingers; it can be carried only when that set hangs
// free of everything else (lifted off its support), which is what `separable` says.
#include <cstdint>
#include <unordered_set>

#include "seil/core/episode.h"
#include "seil/core/point_cloud.h"
#include "seil/core/pose.h"

namespace seil::augment {

struct HeldObject {
  PointCloud held;                               // the held object's points
  PointCloud rest;                               // every other point of the cloud
  Pose grip;                                     // the gripper pose the cloud was split at
  bool separable = false;                        // points lie between the fingers and none connects to a support
  std::unordered_set<std::int64_t> rest_voxels;  // the rest's voxels around the gripper
};

// Voxel side of the connectivity: a gap of two voxels (2 cm) always separates.
inline constexpr double kHeldVoxel_m = 0.01;
// A held set reaching further than this from the gripper's axis, or lower than this below
// its tips, is attached to something that is not carried (a table, a bin).
inline constexpr double kHeldMaxReach_m = 0.15;
inline constexpr double kHeldMaxHang_m = 0.15;

HeldObject split_held_object(const PointCloud& cloud, const RobotState& robot);

// The cloud with the gripper moved to `to`: the held points carried rigidly (the
// translation, and the yaw turn about the gripper's axis), the rest where it was.
PointCloud carried_to(const HeldObject& object, const Pose& to);

// Whether the held points, carried to `to`, stay out of every voxel the rest occupies.
bool carried_clear(const HeldObject& object, const Pose& to);

}  // namespace seil::augment
