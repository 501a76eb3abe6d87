#include "seil/sim/simulation.h"

#include <cmath>

#include "seil/core/error.h"
#include "seil/core/segment.h"

namespace seil::sim {
namespace {

ModelPtr compile_scene(const SceneMjcf& scene, std::string* xml) {
  *xml = scene_xml(scene);
  return compile_mjcf(*xml);
}

}  // namespace

Simulation::Simulation(const SceneMjcf& scene, std::vector<std::string> object_bodies, SimulationConfig config)
    : config_(std::move(config)),
      model_(compile_scene(scene, &xml_)),
      data_(mj_makeData(model_.get())),
      gripper_(model_.get(), config_.control) {
  for (const auto& c : config_.rig.cameras) cameras_.emplace_back(c);
  for (const auto& name : object_bodies) {
    const int body = mj_name2id(model_.get(), mjOBJ_BODY, name.c_str());
    if (body < 0) throw Error("scene: no body named '" + name + "'");
    object_body_.push_back(body);
  }
  table_geom_ = mj_name2id(model_.get(), mjOBJ_GEOM, "table");
  geom_labels_.assign(model_->ngeom, kSegmentTable);
  for (int g = 0; g < model_->ngeom; ++g) {
    const int body = model_->geom_bodyid[g];
    if (gripper_.is_gripper_body(body)) {
      geom_labels_[g] = kSegmentGripper;
      continue;
    }
    const int root = model_->body_rootid[body];
    for (int i = 0; i < num_objects(); ++i) {
      if (model_->body_rootid[object_body_[i]] == root && root != 0) {
        geom_labels_[g] = static_cast<SegmentLabel>(kSegmentObject0 + i);
      }
    }
    if (model_->geom_rgba[4 * g + 3] == 0.0f) geom_labels_[g] = kSegmentNone;  // invisible helpers
  }
  reset();
}

void Simulation::reset() {
  mj_resetData(model_.get(), data_.get());
  gripper_.teleport(data_.get(), start_pose(), 1.0);
  mj_forward(model_.get(), data_.get());
}

void Simulation::advance(int mj_steps) {
  for (int i = 0; i < mj_steps; ++i) mj_step(model_.get(), data_.get());
  // mj_step leaves positions and contacts one integration step behind qpos: refresh them,
  // so that poses, contacts and the holding detector describe the current state.
  mj_forward(model_.get(), data_.get());
}

void Simulation::place_object(int i, const Eigen::Vector3d& p_W, double yaw) {
  set_object_pose(i, p_W, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

void Simulation::set_object_pose(int i, const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_W) {
  const int body = object_body_.at(i);
  const int joint = model_->body_jntadr[body];
  if (model_->body_jntnum[body] != 1 || model_->jnt_type[joint] != mjJNT_FREE) {
    throw Error("scene: object body " + std::to_string(body) + " has no free joint to place it by");
  }
  mjtNum* q = data_->qpos + model_->jnt_qposadr[joint];
  q[0] = p_W.x(), q[1] = p_W.y(), q[2] = p_W.z();
  q[3] = q_W.w(), q[4] = q_W.x(), q[5] = q_W.y(), q[6] = q_W.z();
  mjtNum* v = data_->qvel + model_->jnt_dofadr[joint];
  for (int k = 0; k < 6; ++k) v[k] = 0;
  mj_forward(model_.get(), data_.get());
}

void Simulation::place_fixture(int i, const Eigen::Vector3d& p_W, double yaw) {
  const int body = object_body_.at(i);
  const int mocap = model_->body_mocapid[body];
  if (mocap < 0) throw Error("scene: object body " + std::to_string(body) + " is not a mocap body (a fixture)");
  mjtNum* p = data_->mocap_pos + 3 * mocap;
  mjtNum* q = data_->mocap_quat + 4 * mocap;
  p[0] = p_W.x(), p[1] = p_W.y(), p[2] = p_W.z();
  q[0] = std::cos(yaw / 2), q[1] = 0, q[2] = 0, q[3] = std::sin(yaw / 2);
  mj_forward(model_.get(), data_.get());
}

int Simulation::scalar_joint(const std::string& joint) const {
  const int id = mj_name2id(model_.get(), mjOBJ_JOINT, joint.c_str());
  if (id < 0) throw Error("scene: no joint named '" + joint + "'");
  const int type = model_->jnt_type[id];
  if (type != mjJNT_SLIDE && type != mjJNT_HINGE) throw Error("scene: joint '" + joint + "' has more than one dof");
  return id;
}

double Simulation::joint_position(const std::string& joint) const {
  return data_->qpos[model_->jnt_qposadr[scalar_joint(joint)]];
}

void Simulation::set_joint_position(const std::string& joint, double q) {
  const int id = scalar_joint(joint);
  data_->qpos[model_->jnt_qposadr[id]] = q;
  data_->qvel[model_->jnt_dofadr[id]] = 0;
  mj_forward(model_.get(), data_.get());
}

Eigen::Vector3d Simulation::object_position(int i) const {
  const mjtNum* p = data_->xpos + 3 * object_body_.at(i);
  return {p[0], p[1], p[2]};
}

Eigen::Quaterniond Simulation::object_orientation(int i) const {
  const mjtNum* q = data_->xquat + 4 * object_body_.at(i);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

double Simulation::object_yaw(int i) const {
  const mjtNum* R = data_->xmat + 9 * object_body_.at(i);
  return std::atan2(R[3], R[0]);
}

bool Simulation::bodies_touch(int body_a, int body_b) const {
  // body_b < 0 stands for the table plane.
  const mjModel* m = model_.get();
  auto in_tree = [m](int geom, int root_body) { return m->body_rootid[m->geom_bodyid[geom]] == root_body; };
  const int root_a = m->body_rootid[body_a];
  const int root_b = body_b < 0 ? -1 : m->body_rootid[body_b];
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    if (con.exclude != 0) continue;
    const bool b1 = body_b < 0 ? con.geom1 == table_geom_ : in_tree(con.geom1, root_b);
    const bool b2 = body_b < 0 ? con.geom2 == table_geom_ : in_tree(con.geom2, root_b);
    if ((in_tree(con.geom1, root_a) && b2) || (in_tree(con.geom2, root_a) && b1)) return true;
  }
  return false;
}

bool Simulation::objects_touch(int i, int j) const { return bodies_touch(object_body_.at(i), object_body_.at(j)); }

bool Simulation::object_touches_table(int i) const { return bodies_touch(object_body_.at(i), -1); }

int Simulation::held_object() const {
  int body = -1;
  if (!gripper_.holding(data_.get(), &body)) return -1;
  for (int i = 0; i < num_objects(); ++i) {
    if (model_->body_rootid[object_body_[i]] == body) return i;
  }
  return -1;
}

RobotState Simulation::robot_state() const {
  return RobotState{gripper_.pose(data_.get()), gripper_.opening(data_.get()), gripper_.holding(data_.get())};
}

StepInfo Simulation::step(const Action& action) {
  const Action a = clip_action(action, config_.limits);
  const Pose now = gripper_.pose(data_.get());
  const Eigen::Vector3d wanted = now.position() + Eigen::Vector3d(a.dx, a.dy, a.dz);
  StepInfo info;
  info.clipped = !config_.workspace.contains(wanted);
  info.mj_steps = gripper_.step(model_.get(), data_.get(), a, config_.workspace);
  mj_forward(model_.get(), data_.get());  // as in advance(): kinematics and contacts of the current state
  return info;
}

std::vector<CameraFrame> Simulation::capture() const {
  std::vector<CameraFrame> frames;
  frames.reserve(cameras_.size());
  for (const auto& camera : cameras_) frames.push_back(camera.render(model_.get(), data_.get(), geom_labels_));
  return frames;
}

Observation Simulation::observe() const { return Observation{robot_state(), capture(), state()}; }

std::vector<double> Simulation::state() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::vector<double> s;
  s.reserve(1 + m->nq + 2 * m->nv + m->na + m->nu + 7 * m->nmocap);
  s.push_back(d->time);
  s.insert(s.end(), d->qpos, d->qpos + m->nq);
  s.insert(s.end(), d->qvel, d->qvel + m->nv);
  s.insert(s.end(), d->act, d->act + m->na);
  s.insert(s.end(), d->ctrl, d->ctrl + m->nu);
  s.insert(s.end(), d->mocap_pos, d->mocap_pos + 3 * m->nmocap);
  s.insert(s.end(), d->mocap_quat, d->mocap_quat + 4 * m->nmocap);
  // The solver's warm start: without it a restored scene's next step differs in the last bits.
  s.insert(s.end(), d->qacc_warmstart, d->qacc_warmstart + m->nv);
  return s;
}

void Simulation::set_state(const std::vector<double>& s) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const std::size_t expected = 1 + m->nq + 2 * m->nv + m->na + m->nu + 7 * m->nmocap;
  if (s.size() != expected) {
    throw Error("simulator state: expected " + std::to_string(expected) + " values, got " + std::to_string(s.size()));
  }
  const double* p = s.data();
  d->time = *p++;
  auto take = [&p](mjtNum* dst, int n) {
    std::copy(p, p + n, dst);
    p += n;
  };
  take(d->qpos, m->nq);
  take(d->qvel, m->nv);
  take(d->act, m->na);
  take(d->ctrl, m->nu);
  take(d->mocap_pos, 3 * m->nmocap);
  take(d->mocap_quat, 4 * m->nmocap);
  take(d->qacc_warmstart, m->nv);
  mj_forward(m, d);
  // mj_forward overwrites the warm start with its own solution; put the saved one back so
  // that the next mj_step starts from exactly what the original scene would have.
  std::copy(s.end() - m->nv, s.end(), d->qacc_warmstart);
}

}  // namespace seil::sim
