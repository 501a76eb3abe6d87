#pragma once
// The reference's synthetic floor (calibration.h, FloorFill), in the world frame W.
#include <Eigen/Core>
#include <vector>

#include "seil/sensors/calibration.h"

namespace seil::sensors {

// Grid points at z = -below_table_m over the crop box's xy rectangle (in W) grown by margin_m,
// outside the rectangle itself. Empty when the fill is disabled.
std::vector<Eigen::Vector3f> floor_points(const FloorFill& floor, const Eigen::Vector2d& lo_W,
                                          const Eigen::Vector2d& hi_W);

}  // namespace seil::sensors
