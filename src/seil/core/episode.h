#pragma once
// What an episode records, step by step: the robot's own state, what its depth cameras
// saw, and the action it took. A Transition (s, a, s') is a view of two neighbouring steps.
#include <cstdint>
#include <string>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/camera_frame.h"
#include "seil/core/pose.h"

namespace seil {

// The proprioceptive state a robot knows about itself.
struct RobotState {
  Pose pose;             // fingertip centre and yaw, world frame
  double opening = 1.0;  // measured open ratio in [0, 1] (1 = fully open)
  bool holding = false;  // the holding detector's verdict
};

// One state s_t: the robot state plus the camera frames captured at it, or the cloud fused
// from them already (real cameras: sensors/sensor_fusion.h).
struct Observation {
  RobotState robot;
  std::vector<CameraFrame> frames;
  std::vector<double> sim_state;  // simulator state that restores the scene exactly (empty for real data)
  PointCloud cloud;               // world frame; when non-empty it is the state and `frames` are not fused
};

// The state's fused cloud: `cloud` when the observation holds one, else its frames fused.
PointCloud state_cloud(const Observation& observation, const FusionOptions& options);

struct Transition {
  const Observation* s = nullptr;
  Action a;
  const Observation* s_next = nullptr;
};

// An episode of T actions has T + 1 observations: observations[t] --actions[t]--> observations[t + 1].
struct Episode {
  std::uint64_t seed = 0;  // the seed its initial state was drawn from
  bool success = false;
  std::vector<Observation> observations;
  std::vector<Action> actions;  // metric

  std::size_t num_steps() const { return actions.size(); }
  Transition transition(std::size_t t) const { return Transition{&observations[t], actions[t], &observations[t + 1]}; }
};

}  // namespace seil
