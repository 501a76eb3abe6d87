#include "seil/teleop/recorder.h"

#include <algorithm>
#include <cmath>

#include "seil/core/rng.h"

namespace seil::teleop {

Recorder::Recorder(tasks::Environment& env, std::uint64_t seed, RecorderConfig config)
    : env_(env), seed_(seed), config_(config) {
  start_episode();
}

void Recorder::start_episode() {
  ++episode_index_;
  const std::uint64_t episode_seed = derive_seed(seed_, static_cast<std::uint64_t>(episode_index_));
  env_.reset(episode_seed);
  episode_ = Episode{};
  episode_.seed = episode_seed;
  episode_.observations.push_back(env_.sim().observe());
  step_start_ = target_ = env_.sim().robot_state().pose;
  // Between episodes the gripper goes home and opens, as in the reference.
  p_open_ = 1.0;
  task_success_ = false;
}

void Recorder::clip_target() {
  const ActionLimits& limits = env_.sim().config().limits;
  const Workspace& ws = env_.sim().config().workspace;
  target_.x = std::clamp(std::clamp(target_.x, step_start_.x - limits.dpos_m, step_start_.x + limits.dpos_m), ws.lo.x(),
                         ws.hi.x());
  target_.y = std::clamp(std::clamp(target_.y, step_start_.y - limits.dpos_m, step_start_.y + limits.dpos_m), ws.lo.y(),
                         ws.hi.y());
  target_.z = std::clamp(std::clamp(target_.z, step_start_.z - limits.dpos_m, step_start_.z + limits.dpos_m), ws.lo.z(),
                         ws.hi.z());
  target_.yaw = std::clamp(target_.yaw, step_start_.yaw - limits.drot_rad, step_start_.yaw + limits.drot_rad);
}

void Recorder::advance(double dt_s) {
  target_.x += axes_[0] * config_.speed_m_per_s * dt_s;
  target_.y += axes_[1] * config_.speed_m_per_s * dt_s;
  target_.z += axes_[2] * config_.speed_m_per_s * dt_s;
  target_.yaw += axes_[3] * config_.yaw_speed_rad_per_s * dt_s;
  clip_target();
}

Action Recorder::pending_action() const {
  return Action{p_open_, target_.x - step_start_.x, target_.y - step_start_.y, target_.z - step_start_.z,
                target_.yaw - step_start_.yaw};
}

RecorderSignal Recorder::apply(const InputEvent& event) {
  switch (event.kind) {
    case EventKind::kMoveX:
    case EventKind::kMoveY:
    case EventKind::kMoveZ:
    case EventKind::kMoveYaw:
      axes_[static_cast<int>(event.kind) - static_cast<int>(EventKind::kMoveX)] = std::clamp(event.value, -1.0, 1.0);
      return RecorderSignal::kNone;
    case EventKind::kGrasp:
      p_open_ = p_open_ > 0.5 ? 0.0 : 1.0;
      return RecorderSignal::kNone;
    case EventKind::kRecord: {
      if (env_.steps() >= env_.max_steps()) return RecorderSignal::kStepRefused;
      const Action action = pending_action();
      const tasks::StepOutcome outcome = env_.step(action);
      episode_.actions.push_back(action);
      episode_.observations.push_back(env_.sim().observe());
      task_success_ = outcome.success;
      // The next step starts where this one ended; the target waits there.
      step_start_ = target_ = env_.sim().robot_state().pose;
      return RecorderSignal::kRecorded;
    }
    case EventKind::kSuccess:
      // The person's verdict, as in the reference: the task's own check is reported, not imposed.
      episode_.success = true;
      ++kept_;
      if (on_kept) on_kept(episode_);
      start_episode();
      return RecorderSignal::kKept;
    case EventKind::kAbandon:
      ++abandoned_;
      start_episode();
      return RecorderSignal::kAbandoned;
    case EventKind::kSave:
      return RecorderSignal::kSave;
  }
  return RecorderSignal::kNone;
}

}  // namespace seil::teleop
