#include "seil/tasks/drawer_opening/drawer_opening.h"

#include <cmath>

#include "seil/sim/mjcf_scene.h"
#include "seil/tasks/task_scene.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil::tasks {
namespace {

// Reference stages, the fingers closed throughout: 0.1 m above the grasp point, down to it
// (between the drawer face and the bar), then 0.2 m along the pull axis. The targets are
// fixed in the cabinet's frame (where the handle is while the drawer is closed), so the pull
// ends 0.2 m out however far the drawer has followed. The gripper's fingers then straddle
// the bar's axis (yaw = the pull axis + pi/2, as the reference's drawer yaw + pi/2), wrapped
// to +-pi/2 since the closed fingers look the same either way round.
class DrawerOpeningExpert : public WaypointExpert {
 protected:
  std::optional<Waypoint> waypoint(int stage, const sim::Simulation& sim, const Pose&) const override {
    const CabinetGeometry& c = DrawerOpeningTask::cabinet();
    const Eigen::Vector3d grasp_C(c.handle_x() - DrawerOpeningTask::kGraspBehindBar_m, 0,
                                  c.drawer_centre_z_m - DrawerOpeningTask::kGraspBelowBar_m);
    const Eigen::Vector3d pull_C = grasp_C + Eigen::Vector3d(DrawerOpeningTask::kPullDistance_m, 0, 0);
    const Eigen::Isometry3d X_WC = Eigen::Translation3d(sim.object_position(0)) * sim.object_orientation(0);
    const Eigen::Vector3d grasp = X_WC * grasp_C;
    const Eigen::Vector3d pull = X_WC * pull_C;
    const double yaw = nearest_symmetric_yaw(sim.object_yaw(0) + M_PI / 2, 0.0, M_PI);
    switch (stage) {
      case 0:
        return Waypoint{{grasp.x(), grasp.y(), grasp.z() + DrawerOpeningTask::kApproachHeight_m, yaw}, 0.0, 0.0};
      case 1:
        return Waypoint{{grasp.x(), grasp.y(), grasp.z(), yaw}, 0.0, 0.0};
      case 2:
        return Waypoint{{pull.x(), pull.y(), pull.z(), yaw}, 0.0, 0.0};
      default:
        return std::nullopt;
    }
  }
};

}  // namespace

sim::SceneMjcf DrawerOpeningTask::scene() const {
  const std::string cabinet_xml =
      cabinet_mjcf("cabinet", cabinet(), {0.92, 0.9, 0.86}, {0.55, 0.38, 0.22}, {0.75, 0.75, 0.8});
  return task_scene("drawer_opening.xml", {{"cabinet.xml", sim::mjcf_worldbody_file(cabinet_xml)}});
}

void DrawerOpeningTask::reset(sim::Simulation& sim, Rng& rng) const {
  // Drawn as the reference: its drawer frame's x points from the front to the back, ours
  // along the pull (front) direction, hence the half turn.
  const double yaw = rng.uniform(0.0, 2 * M_PI);
  const double depth = rng.uniform(kMinDepth_m, kMaxDepth_m);
  const double lateral = rng.uniform(-kMaxLateral_m, kMaxLateral_m);
  const Workspace& ws = sim.config().workspace;
  const Eigen::Vector2d centre = 0.5 * (ws.lo + ws.hi).head<2>();
  const Eigen::Vector2d xy = centre + Eigen::Rotation2Dd(yaw) * Eigen::Vector2d(depth, lateral);
  sim.place_fixture(0, {xy.x(), xy.y(), 0.0}, wrap_angle(yaw + M_PI));
  sim.set_joint_position(cabinet_slide_joint("cabinet"), 0.0);
}

bool DrawerOpeningTask::success(const sim::Simulation& sim) const { return opening(sim) > kMinOpening_m; }

std::unique_ptr<Expert> DrawerOpeningTask::make_expert() const { return std::make_unique<DrawerOpeningExpert>(); }

}  // namespace seil::tasks
