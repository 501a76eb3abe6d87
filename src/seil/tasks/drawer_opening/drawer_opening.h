#pragma once
// Drawer Opening: hook the handle of a cabinet's drawer and pull it open (BulletArm's
// CloseLoopDrawerOpeningEnv). The scene is drawer_opening.xml beside this file; the cabinet is
// generated from cabinet() (cabinet_mjcf) and included into it.
#include "seil/tasks/objects.h"
#include "seil/tasks/task.h"

namespace seil::tasks {

class DrawerOpeningTask : public Task {
 public:
  static constexpr double kMinOpening_m = 0.15;
  // The reference puts the cabinet at centre + R(yaw) (U[0.15, 0.2], U[-0.1, 0.1]), yaw the
  // direction from its front to its back; the handle then faces the workspace centre.
  static constexpr double kMinDepth_m = 0.15;
  static constexpr double kMaxDepth_m = 0.2;
  static constexpr double kMaxLateral_m = 0.1;
  // Expert: the closed fingers go down between the drawer face and the bar, and pull. The
  // reference aims 0.03 m behind and 0.04 m below the bar's axis; our gripper's wrist (radius
  // 0.02 m, from 0.08 m above the tips) would then hit the cabinet's top front edge, so the
  // tips stop 0.02 m below the bar, and 0.027 m behind it centres the fingers and the palm in
  // the gap between face and bar (about 1 cm and 5 mm clear of the face).
  static constexpr double kGraspBehindBar_m = 0.027;  // bar axis to fingertip centre, towards the face
  static constexpr double kGraspBelowBar_m = 0.02;    // bar axis to fingertips, down
  static constexpr double kApproachHeight_m = 0.1;
  static constexpr double kPullDistance_m = 0.2;

  std::string name() const override { return "drawer_opening"; }
  sim::SceneMjcf scene() const override;
  std::vector<std::string> object_bodies() const override { return {"cabinet"}; }
  void reset(sim::Simulation& sim, Rng& rng) const override;
  // The drawer is open by more than kMinOpening_m.
  bool success(const sim::Simulation& sim) const override;
  std::unique_ptr<Expert> make_expert() const override;

  static double opening(const sim::Simulation& sim) { return sim.joint_position(cabinet_slide_joint("cabinet")); }
  static const CabinetGeometry& cabinet() {
    static const CabinetGeometry geometry;
    return geometry;
  }
};

}  // namespace seil::tasks
