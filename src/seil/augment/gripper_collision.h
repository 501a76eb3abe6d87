#pragma once
// Does the gripper, placed at a pose, intersect the point cloud? Transition Simulation's
// validity check: a simulated pose is kept only if no cloud point lies inside a finger
// pad or the palm (core/gripper_geometry.h) at that pose and opening.
#include "seil/core/point_cloud.h"
#include "seil/core/pose.h"

namespace seil::augment {

// The cloud's points within `radius_m` (xy) of `centre_W` and below `max_z_m`: the only
// ones a gripper near the centre can touch. Testing many nearby poses against this
// subset instead of the whole cloud is what keeps TS cheap.
PointCloud points_near(const PointCloud& cloud, const Eigen::Vector3d& centre_W, double radius_m, double max_z_m);

// Number of points inside the finger pads or the palm of a gripper at `pose` with the
// given open ratio (0 = closed, 1 = open).
int gripper_collisions(const PointCloud& cloud, const Pose& pose, double open_ratio);

}  // namespace seil::augment
