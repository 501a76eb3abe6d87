#include "seil/tasks/block_stacking/block_stacking.h"

#include <cmath>

#include "seil/tasks/objects.h"
#include "seil/tasks/placement.h"
#include "seil/tasks/task_scene.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil::tasks {
namespace {

// Picks cube_a, places it on cube_b (reference stages: pre-pick, pick, lift, pre-place,
// place, retreat). Cubes are 90-degree symmetric: the grasp yaw is the cube yaw moved to
// within 45 degrees of the gripper's.
class StackingExpert : public WaypointExpert {
 protected:
  std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose& start) const override {
    const bool holding = sim.robot_state().holding;
    const double p_move = holding ? 0.0 : 1.0;
    const Eigen::Vector3d a = sim.object_position(0);
    const Eigen::Vector3d b = sim.object_position(1);
    const double yaw_now = sim.robot_state().pose.yaw;
    const double yaw_a = nearest_symmetric_yaw(sim.object_yaw(0), yaw_now, M_PI / 2);
    const double yaw_b = nearest_symmetric_yaw(sim.object_yaw(1), yaw_now, M_PI / 2);
    switch (stage) {
      case 0:
        return Waypoint{{a.x(), a.y(), a.z() + 0.1, yaw_a}, p_move, 1.0};
      case 1:
        return Waypoint{{a.x(), a.y(), a.z(), yaw_a}, p_move, 0.0};
      case 2:
        return Waypoint{{start.x, start.y, start.z + 0.1, start.yaw}, p_move, 0.0};
      case 3:
        return Waypoint{{b.x(), b.y(), b.z() + 0.1, yaw_b}, p_move, 0.0};
      case 4:
        return Waypoint{{b.x(), b.y(), b.z() + 0.06, yaw_b}, p_move, 1.0};
      case 5:
        return Waypoint{{start.x, start.y, start.z + 0.1, start.yaw}, p_move, 1.0};
      default:
        return std::nullopt;
    }
  }
};

}  // namespace

sim::SceneMjcf BlockStackingTask::scene() const { return task_scene("block_stacking.xml"); }

void BlockStackingTask::reset(sim::Simulation& sim, Rng& rng) const {
  const auto xy = sample_positions(rng, sim.config().workspace, {kPadding_m, kPadding_m}, kPadding_m);
  for (int i = 0; i < 2; ++i) {
    sim.place_object(i, {xy[i].x(), xy[i].y(), cube_half_side(sim, i)}, rng.uniform(-M_PI / 4, M_PI / 4));
  }
}

bool BlockStackingTask::success(const sim::Simulation& sim) const {
  if (sim.robot_state().holding) return false;
  const Eigen::Vector3d a = sim.object_position(0);
  const Eigen::Vector3d b = sim.object_position(1);
  const int upper = a.z() > b.z() ? 0 : 1;
  const int lower = 1 - upper;
  const Eigen::Vector3d offset = sim.object_position(upper) - sim.object_position(lower);
  return sim.objects_touch(upper, lower) && !sim.object_touches_table(upper) &&
         std::abs(offset.x()) <= kMaxOffsetXY_m && std::abs(offset.y()) <= kMaxOffsetXY_m;
}

std::unique_ptr<Expert> BlockStackingTask::make_expert() const { return std::make_unique<StackingExpert>(); }

}  // namespace seil::tasks
