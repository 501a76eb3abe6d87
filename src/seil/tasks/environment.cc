#include "seil/tasks/environment.h"

#include <string>

#include "seil/core/error.h"

namespace seil::tasks {

Environment::Environment(std::unique_ptr<Task> task, sim::SimulationConfig config)
    : task_(std::move(task)),
      sim_(task_->scene(), task_->object_bodies(), std::move(config)),
      max_steps_(task_->max_steps()) {}

void Environment::set_max_steps(int steps) {
  if (steps < 0) throw Error("an episode's step limit must be 0 (the task's) or more, got " + std::to_string(steps));
  max_steps_ = steps == 0 ? task_->max_steps() : steps;
}

void Environment::reset(std::uint64_t seed) {
  Rng rng(seed);
  sim_.reset();
  task_->reset(sim_, rng);
  sim_.advance(kSettleSteps);
  steps_ = 0;
}

StepOutcome Environment::step(const Action& action) {
  StepOutcome outcome;
  outcome.clipped = sim_.step(action).clipped;
  ++steps_;
  if (task_->success(sim_)) {
    sim_.advance(kSuccessCheckSteps);
    outcome.success = task_->success(sim_);
  }
  outcome.done = outcome.success || steps_ >= max_steps();
  return outcome;
}

}  // namespace seil::tasks
