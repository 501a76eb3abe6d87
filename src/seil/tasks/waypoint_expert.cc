#include "seil/tasks/waypoint_expert.h"

#include <cmath>

namespace seil::tasks {

double nearest_symmetric_yaw(double target, double reference, double period) {
  const double offset = target - reference;
  return reference + offset - period * std::round(offset / period);
}

Action WaypointExpert::act(const sim::Simulation& sim) {
  const ActionLimits& limits = sim.config().limits;
  const RobotState robot = sim.robot_state();
  if (!stage_started_) {
    stage_start_ = robot.pose;
    stage_started_ = true;
  }
  const std::optional<Waypoint> wp = waypoint(stage_, sim, stage_start_);
  if (!wp) return Action{robot.opening > 0.5 ? 1.0 : 0.0, 0, 0, 0, 0};

  Action delta{wp->p_moving, wp->goal.x - robot.pose.x, wp->goal.y - robot.pose.y, wp->goal.z - robot.pose.z,
               wrap_angle(wp->goal.yaw - robot.pose.yaw)};
  const bool reached = std::abs(delta.dx) < limits.dpos_m && std::abs(delta.dy) < limits.dpos_m &&
                       std::abs(delta.dz) < limits.dpos_m && std::abs(delta.dyaw) < limits.drot_rad;
  if (reached) {
    delta.p_open = wp->p_arrival;
    ++stage_;
    stage_started_ = false;
  }
  return clip_action(delta, limits);
}

}  // namespace seil::tasks
