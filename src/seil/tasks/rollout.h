#pragma once
// Running whole episodes: the expert (for demonstrations) or any policy that sees only
// what a robot sees (for evaluation). One loop serves both.
#include <cstdint>
#include <functional>

#include "seil/core/episode.h"
#include "seil/tasks/environment.h"

namespace seil::tasks {

// A policy maps the observation (robot state + camera frames) to a metric action.
using PolicyFn = std::function<Action(const Observation&)>;
// Called after reset and after every step, e.g. to render a video frame.
using StepObserver = std::function<void(const sim::Simulation&)>;

struct RolloutOptions {
  bool record_observations = true;  // keep every observation in the episode
  bool capture = true;              // render the cameras (a policy that ignores them can skip it)
  StepObserver on_step;
};

// Resets `env` from `seed` and runs `policy` until done.
Episode rollout(Environment& env, std::uint64_t seed, const PolicyFn& policy, const RolloutOptions& options = {});

// The task's expert planner as a policy (it reads the true state from env's simulation).
Episode expert_episode(Environment& env, std::uint64_t seed, const RolloutOptions& options = {});

// A policy of uniformly random normalised actions (a sanity floor), seeded.
PolicyFn random_policy(std::uint64_t seed, const ActionLimits& limits);

}  // namespace seil::tasks
