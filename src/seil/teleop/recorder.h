#pragma once
// The recorder of teleoperated demonstrations, with the semantics of the reference's gamepad
// recorder (spec: "Teleoperated demonstrations"), and no window: a live view, a gamepad or a
// scripted file feed it the same events (input_event.h).
//
// Within a step the motion axes move a gripper target continuously, at the axes' value times
// a speed, kept within the step space around the step's start pose (at most one action: the
// action limits per axis, and the workspace). "record" sends the action from the start pose to
// the target (with the opening command) to the simulation, stores the transition, and the
// next step starts at the pose reached. "grasp" toggles the opening command (1 open, 0
// closed) the next recorded step carries. "success" ends the episode as kept, "abandon" drops
// it; either resets the scene for the next one.
#include <cstdint>
#include <functional>
#include <string>

#include "seil/core/episode.h"
#include "seil/tasks/environment.h"
#include "seil/teleop/input_event.h"

namespace seil::teleop {

// The clock of a session: the target moves once per tick, and events are applied at the first
// tick at or after their time. Scripted input runs on this clock without waiting, so that a
// replay is the same whatever the machine's speed; live input waits for the wall clock.
inline constexpr double kTick_s = 1.0 / 30.0;

struct RecorderConfig {
  // At a full axis the target crosses one action's reach (2 cm, pi/8) in half a second.
  double speed_m_per_s = 0.04;
  double yaw_speed_rad_per_s = 0.7853981633974483;  // pi / 4
};

// What an applied event did.
enum class RecorderSignal { kNone, kRecorded, kStepRefused, kKept, kAbandoned, kSave };

class Recorder {
 public:
  // Episode k (0, 1, ...) starts from seed derive_seed(seed, k), abandoned ones counted.
  Recorder(tasks::Environment& env, std::uint64_t seed, RecorderConfig config = {});

  // Applies one event at its time; kept episodes are handed to `on_kept`.
  RecorderSignal apply(const InputEvent& event);
  // Moves the target for `dt_s` seconds at the axes' current values.
  void advance(double dt_s);

  // The action "record" would store now: from the step's start pose to the target, metric.
  Action pending_action() const;
  const Pose& step_start() const { return step_start_; }
  const Pose& target() const { return target_; }
  double opening_command() const { return p_open_; }
  const Episode& episode() const { return episode_; }
  int episode_index() const { return episode_index_; }
  int kept() const { return kept_; }
  int abandoned() const { return abandoned_; }
  // True when the environment's own success check has held after the last recorded step.
  bool task_success() const { return task_success_; }
  const tasks::Environment& env() const { return env_; }

  std::function<void(const Episode&)> on_kept;

 private:
  void start_episode();
  void clip_target();

  tasks::Environment& env_;
  std::uint64_t seed_;
  RecorderConfig config_;
  Episode episode_;
  Pose step_start_, target_;
  double p_open_ = 1.0;
  double axes_[4] = {0, 0, 0, 0};
  int episode_index_ = -1;
  int kept_ = 0, abandoned_ = 0;
  bool task_success_ = false;
};

}  // namespace seil::teleop
