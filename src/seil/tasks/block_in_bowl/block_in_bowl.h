#pragma once
// Block in Bowl: put a 5 cm cube into a bowl (BulletArm's CloseLoopBlockInBowlEnv). The
// scene is block_in_bowl.xml beside this file, the cube included; the bowl is generated from
// bowl() (bowl_mjcf) and included into it.
#include "seil/tasks/objects.h"
#include "seil/tasks/task.h"

namespace seil::tasks {

class BlockInBowlTask : public Task {
 public:
  static constexpr double kCubePadding_m = 0.12;
  static constexpr double kBowlPadding_m = 0.17;  // bowl padding and minimum distance to the cube
  static constexpr double kMaxDistanceXY_m = 0.03;
  static constexpr double kMaxTilt_rad = 0.3490658503988659;  // 20 degrees

  std::string name() const override { return "block_in_bowl"; }
  sim::SceneMjcf scene() const override;
  std::vector<std::string> object_bodies() const override { return {"cube", "bowl"}; }
  void reset(sim::Simulation& sim, Rng& rng) const override;
  // Bowl upright (tilt below 20 degrees), cube touching the bowl, xy distance below 3 cm.
  bool success(const sim::Simulation& sim) const override;
  std::unique_ptr<Expert> make_expert() const override;

  static const BowlGeometry& bowl() {
    static const BowlGeometry geometry;
    return geometry;
  }
};

}  // namespace seil::tasks
