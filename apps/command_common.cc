#include "command_common.h"

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "seil/core/error.h"

namespace seil::app {
namespace {

std::atomic<int> g_signal{0};

extern "C" void on_signal(int signal) { g_signal = signal; }

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void prepare_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir + ": --out exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
}

void write_json(const std::string& path, const nlohmann::json& value) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    if (!out) throw Error(path + ": cannot write");
    out << value.dump(2) << "\n";
    if (!out) throw Error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw Error(path + ": cannot move into place: " + ec.message());
}

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void throw_if_interrupted() {
  if (g_signal != 0) throw Error("interrupted by signal " + std::to_string(g_signal.load()) + "; partial output removed");
}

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
  const GripperControl& g = config.control;
  return {{"cameras", cameras},
          {"workspace", {{"lo", vector_json(config.workspace.lo)}, {"hi", vector_json(config.workspace.hi)}}},
          {"action_limits", {{"dpos_m", config.limits.dpos_m}, {"drot_rad", config.limits.drot_rad}}},
          {"gripper_control",
           {{"ramp_steps", g.ramp_steps},
            {"max_move_steps", g.max_move_steps},
            {"min_finger_steps", g.min_finger_steps},
            {"max_finger_steps", g.max_finger_steps},
            {"settle_pos_m", g.settle_pos_m},
            {"settle_yaw_rad", g.settle_yaw_rad},
            {"settle_speed", g.settle_speed},
            {"finger_settle_speed", g.finger_settle_speed},
            {"holding_force_N", g.holding_force_N}}}};
}

}  // namespace seil::app
