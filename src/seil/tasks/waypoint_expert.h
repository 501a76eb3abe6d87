#pragma once
// The reference's expert control (CloseLoopPlanner.getActionByGoalPose): move toward the
// current waypoint with each component of the delta clipped to the per-step limits; a
// waypoint is reached on the step where every component fits within one step, and on that
// step the gripper command switches to the waypoint's arrival value.
#include <optional>

#include "seil/tasks/task.h"

namespace seil::tasks {

struct Waypoint {
  Pose goal;
  double p_moving = 1.0;   // opening commanded while travelling
  double p_arrival = 1.0;  // opening commanded on the step that reaches the goal
};

class WaypointExpert : public Expert {
 public:
  Action act(const sim::Simulation& sim) final;
  int stage() const { return stage_; }

 protected:
  // The waypoint of `stage` given the gripper's pose when the stage began; nullopt when
  // the plan is finished (the expert then holds still).
  virtual std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose& stage_start) const = 0;

 private:
  int stage_ = 0;
  bool stage_started_ = false;
  Pose stage_start_;
};

// Yaw `target` moved by multiples of `period` to lie within period/2 of `reference`.
double nearest_symmetric_yaw(double target, double reference, double period);

}  // namespace seil::tasks
