#include "seil/tasks/block_in_bowl/block_in_bowl.h"

#include <cmath>

#include "seil/sim/mjcf_scene.h"
#include "seil/tasks/placement.h"
#include "seil/tasks/task_scene.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil::tasks {
namespace {

// Reference stages: pre-grasp (0.1 above, open), grasp at the cube centre (close),
// post-grasp lift, above the bowl (0.1 above its base), open. Yaw is the cube's, unwrapped.
class BlockInBowlExpert : public WaypointExpert {
 protected:
  std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose& start) const override {
    const double p_move = sim.robot_state().holding ? 0.0 : 1.0;
    const Eigen::Vector3d cube = sim.object_position(0);
    const Eigen::Vector3d bowl = sim.object_position(1);
    const double yaw = sim.object_yaw(0);
    switch (stage) {
      case 0:
        return Waypoint{{cube.x(), cube.y(), cube.z() + 0.1, yaw}, p_move, 1.0};
      case 1:
        return Waypoint{{cube.x(), cube.y(), cube.z(), yaw}, p_move, 0.0};
      case 2:
        return Waypoint{{start.x, start.y, start.z + 0.1, start.yaw}, p_move, 0.0};
      case 3:
        return Waypoint{{bowl.x(), bowl.y(), bowl.z() + 0.1, start.yaw}, p_move, 1.0};
      default:
        return std::nullopt;
    }
  }
};

}  // namespace

sim::SceneMjcf BlockInBowlTask::scene() const {
  return task_scene("block_in_bowl.xml",
                    {{"bowl.xml", sim::mjcf_worldbody_file(bowl_mjcf("bowl", bowl(), {0.9, 0.85, 0.7}))}});
}

void BlockInBowlTask::reset(sim::Simulation& sim, Rng& rng) const {
  const auto xy = sample_positions(rng, sim.config().workspace, {kCubePadding_m, kBowlPadding_m}, kBowlPadding_m);
  sim.place_object(0, {xy[0].x(), xy[0].y(), cube_half_side(sim, 0)}, rng.uniform(-M_PI / 2, M_PI / 2));
  sim.place_object(1, {xy[1].x(), xy[1].y(), 0.0}, rng.uniform(-M_PI, M_PI));
}

bool BlockInBowlTask::success(const sim::Simulation& sim) const {
  const Eigen::Matrix3d R_WB = sim.object_orientation(1).toRotationMatrix();
  const bool upright = R_WB(2, 2) > std::cos(kMaxTilt_rad);
  const Eigen::Vector3d offset = sim.object_position(0) - sim.object_position(1);
  return upright && sim.objects_touch(0, 1) && offset.head<2>().norm() < kMaxDistanceXY_m;
}

std::unique_ptr<Expert> BlockInBowlTask::make_expert() const { return std::make_unique<BlockInBowlExpert>(); }

}  // namespace seil::tasks
