#pragma once
// Closed-loop evaluation: episodes from seeds derived from `seed` (skipping any seed of the
// demonstrations, so that no evaluation starts from a demonstrated initial state), the
// policy acting on what the cameras see. Deterministic per seed; episodes can run on
// several worker threads (one environment each) with the same results.
#include <cstdint>
#include <functional>
#include <set>
#include <vector>

#include "seil/tasks/rollout.h"

namespace seil::eval {

struct EvalOptions {
  int episodes = 50;
  std::uint64_t seed = 1000003;
  std::set<std::uint64_t> excluded_seeds;  // the demonstrations' initial-state seeds
  tasks::StepObserver on_step;             // e.g. a video frame per step (one worker only)
  // In the worker's thread before each episode, e.g. to seed a stochastic policy's sampler
  // from the episode's seed.
  std::function<void(std::uint64_t seed)> on_episode_start;
  // After each episode, one call at a time (in completion order when several workers run).
  std::function<void(int index, const Episode&)> on_episode;
};

struct EvalResult {
  int episodes = 0;
  int successes = 0;
  double success_rate = 0.0;
  double mean_steps = 0.0;
  double seconds = 0.0;
  std::vector<std::uint64_t> seeds;
  std::vector<bool> success;
  std::vector<int> steps;
};

// The seeds evaluate() uses, in order.
std::vector<std::uint64_t> evaluation_seeds(const EvalOptions& options);

// Episodes spread over `envs`, one worker thread each when there are several (each worker's
// tensor library then runs on its share of the caller's threads). `policy` must be safe to
// call from several threads at once (PolicyRunner is).
EvalResult evaluate(const std::vector<tasks::Environment*>& envs, const tasks::PolicyFn& policy,
                    const EvalOptions& options);
EvalResult evaluate(tasks::Environment& env, const tasks::PolicyFn& policy, const EvalOptions& options);

}  // namespace seil::eval
