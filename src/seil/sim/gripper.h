#pragma once
// A floating parallel-jaw gripper: the palm is a free body welded to a mocap target, the
// two fingers are slide joints driven by force-limited position actuators. Grasps hold
// through contact friction. Frame G: origin at the fingertip centre, fingers separate
// along G's x axis (so at yaw 0 along world x, as in the reference).
#include <mujoco/mujoco.h>

#include <string>

#include "seil/core/action.h"
#include "seil/core/gripper_geometry.h"
#include "seil/core/pose.h"

namespace seil::sim {

// The gripper's MJCF file (a scene includes it as gripper.xml): its body tree at pose `at`, its
// weld and its actuators. Generated, since the sizes are GripperGeometry's, which the gripper's
// control and the observation's gripper collisions use too.
std::string gripper_mjcf(const Pose& at);

// Settings of the per-step motion (measured: ramping the target over 20 mj_steps
// and holding until settled is what kept grasped cubes in the fingers).
struct GripperControl {
  int ramp_steps = 20;
  int max_move_steps = 300;
  int min_finger_steps = 10;
  int max_finger_steps = 200;
  double settle_pos_m = 1e-3;
  double settle_yaw_rad = 0.01;
  double settle_speed = 0.01;         // m/s (and rad/s / 10 for yaw)
  double finger_settle_speed = 2e-3;  // m/s
  double holding_force_N = 0.05;
};

class Gripper {
 public:
  Gripper(const mjModel* model, GripperControl control = {});

  Pose pose(const mjData* data) const;       // measured, from the palm body
  double opening(const mjData* data) const;  // measured open ratio in [0, 1]
  // True when both pads touch the same body (other than the table) with normal force
  // above control.holding_force_N; `held_body` receives its id (or -1).
  bool holding(const mjData* data, int* held_body = nullptr) const;

  // Places palm, target and fingers at `pose` with the given opening, at rest.
  void teleport(mjData* data, const Pose& pose, double open_ratio) const;

  // One environment step: moves the target by the (already clipped) metric deltas from the
  // measured pose, clipped to `workspace`, then drives the fingers to action.p_open.
  // Returns the number of mj_steps taken.
  int step(const mjModel* model, mjData* data, const Action& action, const Workspace& workspace) const;

  bool is_gripper_body(int body_id) const;
  int palm_body() const { return palm_body_; }

 private:
  int drive_fingers(const mjModel* model, mjData* data) const;

  GripperControl control_;
  int mocap_id_ = -1;
  int palm_body_ = -1;
  int finger_qpos_[2] = {-1, -1};
  int finger_dof_[2] = {-1, -1};
  int finger_actuator_[2] = {-1, -1};
  int pad_geom_[2] = {-1, -1};
  int table_geom_ = -1;
  int palm_qpos_ = -1;
  int palm_dof_ = -1;
  const mjModel* model_;
};

}  // namespace seil::sim
