#pragma once
// Shoe Packing: put two shoes into the two slots of a shoe rack (BulletArm's
// CloseLoopShoePacking). The scene is shoe_packing.xml beside this file, the shoes included;
// the rack is generated from rack() (shoe_rack_mjcf) and included into it.
#include <Eigen/Core>

#include "seil/tasks/objects.h"
#include "seil/tasks/task.h"

namespace seil::tasks {

class ShoePackingTask : public Task {
 public:
  // The reference's rack padding, 0.6125, exceeds the 0.4 m workspace: numpy then draws from
  // the reversed interval, which is the same as this padding (0.8 - 0.6125).
  static constexpr double kRackPadding_m = 0.1875;
  static constexpr double kShoePadding_m = 0.175;  // shoe padding and minimum distance between all three
  static constexpr double kMaxSlotDistanceXY_m = 0.04;
  static constexpr double kMaxTilt_rad = 0.3490658503988659;  // 20 degrees, the reference's pi/9
  // Expert heights above the shoe's sole (grasp) and above the slot (release), as the reference.
  static constexpr double kApproachHeight_m = 0.15;
  static constexpr double kGraspHeight_m = 0.005;
  static constexpr double kReleaseHeight_m = 0.06;

  std::string name() const override { return "shoe_packing"; }
  sim::SceneMjcf scene() const override;
  // The rack (a fixture) and the two shoes.
  std::vector<std::string> object_bodies() const override { return {"shoe_rack", "shoe_a", "shoe_b"}; }
  void reset(sim::Simulation& sim, Rng& rng) const override;
  // Both shoes upright (tilt below 20 degrees) and touching the rack, each within 4 cm (xy)
  // of a different slot.
  bool success(const sim::Simulation& sim) const override;
  std::unique_ptr<Expert> make_expert() const override;

  // Slot k (0: rack y = -offset, 1: +offset) in the world: on the rack's top.
  static Eigen::Vector3d slot(const sim::Simulation& sim, int k);
  static const ShoeRackGeometry& rack() {
    static const ShoeRackGeometry geometry;
    return geometry;
  }
};

}  // namespace seil::tasks
