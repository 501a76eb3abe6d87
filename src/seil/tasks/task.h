#pragma once
// The interface every task implements (one folder per task under tasks/): its objects in
// the scene, the initial-state distribution, the success check and the expert planner.
#include <memory>
#include <string>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/rng.h"
#include "seil/sim/simulation.h"

namespace seil::tasks {

// A closed-loop, state-based planner: it reads the simulator's true object poses.
class Expert {
 public:
  virtual ~Expert() = default;
  virtual Action act(const sim::Simulation& sim) = 0;  // metric, already within the per-step limits
};

class Task {
 public:
  virtual ~Task() = default;
  virtual std::string name() const = 0;
  virtual sim::SceneMjcf scene() const = 0;  // task_scene.h
  virtual std::vector<std::string> object_bodies() const = 0;
  // Draws the objects' initial poses; `sim` has just been reset.
  virtual void reset(sim::Simulation& sim, Rng& rng) const = 0;
  virtual bool success(const sim::Simulation& sim) const = 0;
  virtual std::unique_ptr<Expert> make_expert() const = 0;
  virtual int max_steps() const { return 100; }
};

}  // namespace seil::tasks
