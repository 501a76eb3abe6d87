#include "seil/sim/gripper.h"

#include <cmath>

#include "seil/core/error.h"
#include "seil/sim/mjcf_scene.h"

namespace seil::sim {
namespace {

void yaw_quat(double yaw, mjtNum quat[4]) {
  quat[0] = std::cos(yaw / 2);
  quat[1] = 0;
  quat[2] = 0;
  quat[3] = std::sin(yaw / 2);
}

double quat_yaw(const mjtNum quat[4]) { return 2.0 * std::atan2(quat[3], quat[0]); }

int require(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw Error(std::string("gripper: the scene has no '") + name + "'");
  return id;
}

std::string gripper_bodies(const Pose& at) {
  const double G = GripperGeometry::kPadHalfLength_m;
  const std::string pos = mjcf_numbers({at.x, at.y, at.z});
  const std::string quat = mjcf_numbers({std::cos(at.yaw / 2), 0, 0, std::sin(at.yaw / 2)});
  const std::string pad_size =
      mjcf_numbers({GripperGeometry::kPadHalfThickness_m, GripperGeometry::kPadHalfWidth_m, G});
  const std::string travel = mjcf_numbers({0, GripperGeometry::kMaxFingerTravel_m});
  const std::string palm_z = mjcf_numbers({GripperGeometry::kPalmCentreZ_m});
  const std::string palm_size =
      mjcf_numbers({GripperGeometry::kPalmHalfX_m, GripperGeometry::kPalmHalfY_m, GripperGeometry::kPalmHalfZ_m});
  std::string xml;
  xml += "    <body name=\"gripper_target\" mocap=\"true\" pos=\"" + pos + "\" quat=\"" + quat + "\"/>\n";
  xml += "    <body name=\"gripper\" pos=\"" + pos + "\" quat=\"" + quat + "\">\n";
  xml += "      <freejoint name=\"gripper_free\"/>\n";
  xml += "      <geom name=\"palm\" type=\"box\" size=\"" + palm_size + "\" pos=\"0 0 " + palm_z +
         "\" mass=\"0.3\" rgba=\"0.25 0.25 0.3 1\"/>\n";
  xml += "      <geom name=\"wrist\" type=\"cylinder\" size=\"0.02 0.04\" pos=\"0 0 " + mjcf_numbers({2 * G + 0.06}) +
         "\" mass=\"0.1\" rgba=\"0.3 0.3 0.35 1\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const char* name = side == 0 ? "left" : "right";
    const double sign = side == 0 ? 1.0 : -1.0;
    xml += std::string("      <body name=\"finger_") + name + "\">\n";
    xml += std::string("        <joint name=\"finger_") + name + "\" type=\"slide\" axis=\"" +
           mjcf_numbers({sign, 0, 0}) + "\" range=\"" + travel + "\" damping=\"10\"/>\n";
    xml += std::string("        <geom name=\"pad_") + name + "\" type=\"box\" size=\"" + pad_size + "\" pos=\"" +
           mjcf_numbers({sign * GripperGeometry::kPadHalfThickness_m, 0, G}) +
           "\" mass=\"0.05\" rgba=\"0.15 0.15 0.15 1\"/>\n";
    xml += "      </body>\n";
  }
  xml += "    </body>\n";
  return xml;
}

std::string gripper_extras() {
  const std::string range = mjcf_numbers({0, GripperGeometry::kMaxFingerTravel_m});
  return R"(  <equality>
    <weld body1="gripper_target" body2="gripper" solref="0.01 1"/>
  </equality>
  <contact>
    <exclude body1="finger_left" body2="finger_right"/>
  </contact>
  <actuator>
    <position name="finger_left" joint="finger_left" kp="1000" ctrlrange=")" +
         range + R"(" forcerange="-10 10"/>
    <position name="finger_right" joint="finger_right" kp="1000" ctrlrange=")" +
         range + R"(" forcerange="-10 10"/>
  </actuator>
)";
}

}  // namespace

std::string gripper_mjcf(const Pose& at) {
  return "<mujoco>\n  <worldbody>\n" + gripper_bodies(at) + "  </worldbody>\n" + gripper_extras() + "</mujoco>\n";
}

Gripper::Gripper(const mjModel* model, GripperControl control) : control_(control), model_(model) {
  const int target_body = require(model, mjOBJ_BODY, "gripper_target");
  mocap_id_ = model->body_mocapid[target_body];
  palm_body_ = require(model, mjOBJ_BODY, "gripper");
  const int free_joint = require(model, mjOBJ_JOINT, "gripper_free");
  palm_qpos_ = model->jnt_qposadr[free_joint];
  palm_dof_ = model->jnt_dofadr[free_joint];
  const char* joints[2] = {"finger_left", "finger_right"};
  const char* pads[2] = {"pad_left", "pad_right"};
  for (int i = 0; i < 2; ++i) {
    const int joint = require(model, mjOBJ_JOINT, joints[i]);
    finger_qpos_[i] = model->jnt_qposadr[joint];
    finger_dof_[i] = model->jnt_dofadr[joint];
    finger_actuator_[i] = require(model, mjOBJ_ACTUATOR, joints[i]);
    pad_geom_[i] = require(model, mjOBJ_GEOM, pads[i]);
  }
  table_geom_ = mj_name2id(model, mjOBJ_GEOM, "table");
}

Pose Gripper::pose(const mjData* data) const {
  const mjtNum* p = data->xpos + 3 * palm_body_;
  const mjtNum* R = data->xmat + 9 * palm_body_;
  return Pose{p[0], p[1], p[2], std::atan2(R[3], R[0])};
}

double Gripper::opening(const mjData* data) const {
  const double q = 0.5 * (data->qpos[finger_qpos_[0]] + data->qpos[finger_qpos_[1]]);
  return std::clamp(q / GripperGeometry::kMaxFingerTravel_m, 0.0, 1.0);
}

bool Gripper::is_gripper_body(int body_id) const {
  return body_id >= 0 && model_->body_rootid[body_id] == model_->body_rootid[palm_body_];
}

bool Gripper::holding(const mjData* data, int* held_body) const {
  int touched[2] = {-1, -1};
  for (int i = 0; i < data->ncon; ++i) {
    const mjContact& c = data->contact[i];
    if (c.exclude != 0) continue;
    for (int side = 0; side < 2; ++side) {
      int other = -1;
      if (c.geom1 == pad_geom_[side]) other = c.geom2;
      if (c.geom2 == pad_geom_[side]) other = c.geom1;
      if (other < 0 || other == table_geom_) continue;
      const int body = model_->body_rootid[model_->geom_bodyid[other]];
      if (body == 0 || is_gripper_body(body)) continue;
      mjtNum force[6];
      mj_contactForce(model_, data, i, force);
      if (force[0] > control_.holding_force_N) touched[side] = body;
    }
  }
  const bool holds = touched[0] >= 0 && touched[0] == touched[1];
  if (held_body) *held_body = holds ? touched[0] : -1;
  return holds;
}

void Gripper::teleport(mjData* data, const Pose& pose, double open_ratio) const {
  mjtNum quat[4];
  yaw_quat(pose.yaw, quat);
  const mjtNum pos[3] = {pose.x, pose.y, pose.z};
  for (int k = 0; k < 3; ++k) {
    data->mocap_pos[3 * mocap_id_ + k] = pos[k];
    data->qpos[palm_qpos_ + k] = pos[k];
  }
  for (int k = 0; k < 4; ++k) {
    data->mocap_quat[4 * mocap_id_ + k] = quat[k];
    data->qpos[palm_qpos_ + 3 + k] = quat[k];
  }
  for (int k = 0; k < 6; ++k) data->qvel[palm_dof_ + k] = 0;
  const double q = std::clamp(open_ratio, 0.0, 1.0) * GripperGeometry::kMaxFingerTravel_m;
  for (int i = 0; i < 2; ++i) {
    data->qpos[finger_qpos_[i]] = q;
    data->qvel[finger_dof_[i]] = 0;
    data->ctrl[finger_actuator_[i]] = q;
  }
}

int Gripper::step(const mjModel* model, mjData* data, const Action& action, const Workspace& workspace) const {
  const Pose now = pose(data);
  const Eigen::Vector3d target = workspace.clip(now.position() + Eigen::Vector3d(action.dx, action.dy, action.dz));
  mjtNum* mocap_pos = data->mocap_pos + 3 * mocap_id_;
  mjtNum* mocap_quat = data->mocap_quat + 4 * mocap_id_;
  const Eigen::Vector3d start(mocap_pos[0], mocap_pos[1], mocap_pos[2]);
  const double start_yaw = quat_yaw(mocap_quat);
  const double target_yaw = start_yaw + wrap_angle(now.yaw + action.dyaw - start_yaw);

  int steps = 0;
  for (int i = 1; i <= control_.ramp_steps; ++i) {
    const double s = static_cast<double>(i) / control_.ramp_steps;
    const Eigen::Vector3d p = start + s * (target - start);
    for (int k = 0; k < 3; ++k) mocap_pos[k] = p[k];
    yaw_quat(start_yaw + s * (target_yaw - start_yaw), mocap_quat);
    mj_step(model, data);
    ++steps;
  }
  while (steps < control_.max_move_steps) {
    const Pose at = pose(data);
    const double pos_err = (at.position() - target).norm();
    const double yaw_err = std::abs(wrap_angle(at.yaw - target_yaw));
    const mjtNum* v = data->qvel + palm_dof_;  // free joint: linear then angular velocity
    const double lin = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double ang = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
    if (pos_err < control_.settle_pos_m && yaw_err < control_.settle_yaw_rad && lin < control_.settle_speed &&
        ang < 10 * control_.settle_speed) {
      break;
    }
    mj_step(model, data);
    ++steps;
  }
  const double q = std::clamp(action.p_open, 0.0, 1.0) * GripperGeometry::kMaxFingerTravel_m;
  for (int i = 0; i < 2; ++i) data->ctrl[finger_actuator_[i]] = q;
  return steps + drive_fingers(model, data);
}

int Gripper::drive_fingers(const mjModel* model, mjData* data) const {
  int steps = 0;
  while (steps < control_.max_finger_steps) {
    if (steps >= control_.min_finger_steps && std::abs(data->qvel[finger_dof_[0]]) < control_.finger_settle_speed &&
        std::abs(data->qvel[finger_dof_[1]]) < control_.finger_settle_speed) {
      break;
    }
    mj_step(model, data);
    ++steps;
  }
  return steps;
}

}  // namespace seil::sim
