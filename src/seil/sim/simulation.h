#pragma once
// One simulated scene: MuJoCo physics, the gripper, and the depth-camera rig whose fused
// cloud is the state. Tasks place and read their objects through it; nothing here knows
// about any particular task.
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/core/pose.h"
#include "seil/sim/camera_rig.h"
#include "seil/sim/gripper.h"
#include "seil/sim/mjcf_scene.h"

namespace seil::sim {

struct SimulationConfig {
  CameraRigConfig rig = CameraRigConfig::reference();
  GripperControl control;
  Workspace workspace;
  ActionLimits limits;
};

struct StepInfo {
  bool clipped = false;  // the workspace clip changed the commanded position
  int mj_steps = 0;
};

class Simulation {
 public:
  // object_bodies: the task's root bodies in order; object i gets segment label
  // kSegmentObject0 + i. Every other non-gripper geom is labelled as table/scenery.
  Simulation(const SceneMjcf& scene, std::vector<std::string> object_bodies, SimulationConfig config = {});

  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  mjData* mutable_data() { return data_.get(); }
  const SimulationConfig& config() const { return config_; }
  const Gripper& gripper() const { return gripper_; }
  const std::string& xml() const { return xml_; }  // self-contained: its includes expanded

  // Back to the model's initial state with the gripper at the start pose, open.
  void reset();
  void advance(int mj_steps);

  // Objects (index into object_bodies).
  int num_objects() const { return static_cast<int>(object_body_.size()); }
  int object_body(int i) const { return object_body_[i]; }
  // Sets a free-floating object's pose and zeroes its velocity (no-op position for fixed bodies is an error).
  void place_object(int i, const Eigen::Vector3d& p_W, double yaw);
  void set_object_pose(int i, const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_W);
  // Fixtures (a cabinet, a rack): objects whose root is a mocap body, so that nothing can push
  // them, yet each episode puts them elsewhere. Their child bodies keep their joints. Throws
  // for an object whose root is not a mocap body.
  void place_fixture(int i, const Eigen::Vector3d& p_W, double yaw);
  // Position of a one-dof (slide or hinge) joint, and setting it at rest, by joint name (a
  // drawer's opening, say); both throw for an unknown or multi-dof joint.
  double joint_position(const std::string& joint) const;
  void set_joint_position(const std::string& joint, double q);
  Eigen::Vector3d object_position(int i) const;
  Eigen::Quaterniond object_orientation(int i) const;
  double object_yaw(int i) const;
  // Contact between any geoms of the two objects' body trees / with the table plane.
  bool objects_touch(int i, int j) const;
  bool object_touches_table(int i) const;
  // Index of the object the gripper holds, or -1.
  int held_object() const;

  RobotState robot_state() const;
  // Clips the action to the per-step limits, then moves (workspace-clipped) and grips.
  StepInfo step(const Action& action);

  std::vector<CameraFrame> capture() const;
  Observation observe() const;  // robot state + camera frames + simulator state

  std::vector<double> state() const;
  void set_state(const std::vector<double>& state);  // throws on a size mismatch

 private:
  bool bodies_touch(int body_a, int body_b_or_table) const;
  int scalar_joint(const std::string& joint) const;

  SimulationConfig config_;
  std::string xml_;
  ModelPtr model_;
  DataPtr data_;
  Gripper gripper_;
  std::vector<DepthCamera> cameras_;
  std::vector<int> object_body_;
  std::vector<SegmentLabel> geom_labels_;
  int table_geom_ = -1;
};

}  // namespace seil::sim
