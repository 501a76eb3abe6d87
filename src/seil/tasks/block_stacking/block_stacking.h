#pragma once
// Block Stacking: put one 5 cm cube on the other (BulletArm's CloseLoopBlockStackingEnv).
// The scene, both cubes included, is block_stacking.xml beside this file.
#include "seil/tasks/task.h"

namespace seil::tasks {

class BlockStackingTask : public Task {
 public:
  static constexpr double kPadding_m = 0.12;       // placement padding and minimum distance
  static constexpr double kMaxOffsetXY_m = 0.025;  // per-axis xy tolerance of a stack

  std::string name() const override { return "block_stacking"; }
  sim::SceneMjcf scene() const override;
  std::vector<std::string> object_bodies() const override { return {"cube_a", "cube_b"}; }
  void reset(sim::Simulation& sim, Rng& rng) const override;
  // Not holding; the upper cube touches the lower one and not the table; per-axis xy
  // offset at most kMaxOffsetXY_m.
  bool success(const sim::Simulation& sim) const override;
  std::unique_ptr<Expert> make_expert() const override;
};

}  // namespace seil::tasks
