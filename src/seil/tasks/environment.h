#pragma once
// A task's episode loop over one Simulation: reset from a seed, step with metric actions,
// report done and success. Success must hold twice, settle_check_steps mj_steps apart
// (the reference's guard against a stack that is about to topple).
#include <cstdint>
#include <memory>

#include "seil/tasks/task.h"

namespace seil::tasks {

struct StepOutcome {
  bool done = false;
  bool success = false;
  bool clipped = false;  // the workspace clip was active
};

class Environment {
 public:
  Environment(std::unique_ptr<Task> task, sim::SimulationConfig config = {});

  // Draws the initial state from `seed` (deterministic) and returns the step count to 0.
  void reset(std::uint64_t seed);
  StepOutcome step(const Action& action);

  const Task& task() const { return *task_; }
  const sim::Simulation& sim() const { return sim_; }
  sim::Simulation& mutable_sim() { return sim_; }
  int steps() const { return steps_; }
  // The episode's step limit: the task's, unless a measurement asks for another.
  int max_steps() const { return max_steps_; }
  // STEPS 0 restores the task's own limit (as `seil eval --max-steps 0`); negative is an error.
  void set_max_steps(int steps);

  static constexpr int kSettleSteps = 100;        // mj_steps for objects to come to rest after reset
  static constexpr int kSuccessCheckSteps = 100;  // mj_steps between the two success checks

 private:
  std::unique_ptr<Task> task_;
  sim::Simulation sim_;
  int steps_ = 0;
  int max_steps_;
};

}  // namespace seil::tasks
