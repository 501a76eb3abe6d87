#pragma once
// `seil eval (--checkpoint FILE | --policy random --task T | --server ws://HOST:PORT) --episodes N
//  --seed S --out DIR [--video] [--trace] [--workers W]`
// With --server the simulator is the robot: it sends a policy server (seil serve) only what a robot
// has, its fused cloud, gripper pose, opening and holding flag, and executes the actions that come
// back; the task, the simulation and the demonstrations' seeds come from the server's metadata.
#include <cstdint>
#include <string>
#include <vector>

#include "seil/data/json_fields.h"

namespace seil::jobs {

struct EvalRunOptions {
  std::string checkpoint;
  std::string policy;  // "random" for the uniformly random floor
  std::string task;    // with --policy random
  std::string server;  // ws://HOST:PORT of `seil serve`
  int episodes = 50;
  std::uint64_t seed = 2000003;
  std::string out;
  bool video = false;
  bool trace = false;  // OUT/trace.csv: every step's robot state and the policy's action
  std::string device = "cpu";
  int workers = 0;    // episodes in parallel threads (0: one per hardware thread)
  int max_steps = 0;  // each episode's step limit (0: the task's)
};

// OUT/summary.json of an evaluation.
struct EpisodeOutcome {
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;
};
struct EvalSummary {
  std::string task;
  int episodes = 0, successes = 0;
  double success_rate = 0.0, mean_steps = 0.0, seconds = 0.0;
  std::vector<EpisodeOutcome> per_episode;
};
template <class F>
void fields(EpisodeOutcome& s, F&& f) {
  f("seed", s.seed);
  f("success", s.success);
  f("steps", s.steps);
}
template <class F>
void fields(EvalSummary& s, F&& f) {
  f("task", s.task);
  f("episodes", s.episodes);
  f("successes", s.successes);
  f("success_rate", s.success_rate);
  f("mean_steps", s.mean_steps);
  f("seconds", s.seconds);
  f("per_episode", s.per_episode);
}
SEIL_JSON_FIELDS(EpisodeOutcome)
SEIL_JSON_FIELDS(EvalSummary)

EvalSummary run_eval(const EvalRunOptions& options);

}  // namespace seil::jobs
