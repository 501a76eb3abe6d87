#include "seil/sim/config_json.h"

#include "seil/core/error.h"

namespace seil::sim {
namespace {

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d json_vector(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

// Every gripper-control field once, for both directions.
template <typename Visit>
void visit_control(GripperControl& g, Visit&& v) {
  v("ramp_steps", g.ramp_steps);
  v("max_move_steps", g.max_move_steps);
  v("min_finger_steps", g.min_finger_steps);
  v("max_finger_steps", g.max_finger_steps);
  v("settle_pos_m", g.settle_pos_m);
  v("settle_yaw_rad", g.settle_yaw_rad);
  v("settle_speed", g.settle_speed);
  v("finger_settle_speed", g.finger_settle_speed);
  v("holding_force_N", g.holding_force_N);
}

}  // namespace

nlohmann::json simulation_config_json(const SimulationConfig& config) {
  nlohmann::json cameras = nlohmann::json::array();
  for (const auto& c : config.rig.cameras) {
    cameras.push_back({{"name", c.name},
                       {"eye_W", vector_json(c.eye_W)},
                       {"target_W", vector_json(c.target_W)},
                       {"up_W", vector_json(c.up_W)},
                       {"fovy_deg", c.fovy_deg},
                       {"resolution", c.resolution},
                       {"near_m", c.near_m},
                       {"far_m", c.far_m}});
  }
  nlohmann::json control;
  GripperControl g = config.control;
  visit_control(g, [&control](const char* key, auto& value) { control[key] = value; });
  return {{"cameras", cameras},
          {"workspace", {{"lo", vector_json(config.workspace.lo)}, {"hi", vector_json(config.workspace.hi)}}},
          {"action_limits", {{"dpos_m", config.limits.dpos_m}, {"drot_rad", config.limits.drot_rad}}},
          {"gripper_control", control}};
}

SimulationConfig simulation_config_from_json(const nlohmann::json& j, const std::string& source) {
  SimulationConfig config;
  try {
    if (j.contains("cameras")) {
      config.rig.cameras.clear();
      for (const auto& c : j.at("cameras")) {
        DepthCameraConfig camera;
        camera.name = c.at("name").get<std::string>();
        camera.eye_W = json_vector(c.at("eye_W"));
        camera.target_W = json_vector(c.at("target_W"));
        camera.up_W = json_vector(c.at("up_W"));
        camera.fovy_deg = c.at("fovy_deg").get<double>();
        camera.resolution = c.at("resolution").get<int>();
        camera.near_m = c.at("near_m").get<double>();
        camera.far_m = c.at("far_m").get<double>();
        config.rig.cameras.push_back(camera);
      }
    }
    if (j.contains("workspace")) {
      config.workspace.lo = json_vector(j.at("workspace").at("lo"));
      config.workspace.hi = json_vector(j.at("workspace").at("hi"));
    }
    if (j.contains("action_limits")) {
      config.limits.dpos_m = j.at("action_limits").at("dpos_m").get<double>();
      config.limits.drot_rad = j.at("action_limits").at("drot_rad").get<double>();
    }
    if (j.contains("gripper_control")) {
      const nlohmann::json& control = j.at("gripper_control");
      visit_control(config.control, [&control](const char* key, auto& value) {
        if (control.contains(key)) value = control.at(key).get<std::decay_t<decltype(value)>>();
      });
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": field 'simulation': " + e.what());
  }
  return config;
}

SimulationConfig simulation_config_of_env_args(const nlohmann::json& env_args, const std::string& source) {
  const nlohmann::json::json_pointer at("/env_kwargs/simulation");
  return env_args.is_object() && env_args.contains(at) ? simulation_config_from_json(env_args.at(at), source)
                                                       : SimulationConfig{};
}

}  // namespace seil::sim
