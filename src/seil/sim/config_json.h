#pragma once
// SimulationConfig <-> JSON: written to config.json and to a dataset's env_args at collect,
// read back so that evaluation simulates the same sensors, workspace and gripper.
#include <nlohmann/json.hpp>
#include <string>

#include "seil/sim/simulation.h"

namespace seil::sim {

nlohmann::json simulation_config_json(const SimulationConfig& config);
// Missing keys keep the defaults; a mistyped one is a seil::Error naming `source`.
SimulationConfig simulation_config_from_json(const nlohmann::json& j, const std::string& source);
// The simulation a dataset's env_args record (collect writes it under env_kwargs/simulation);
// the defaults for a file that records none.
SimulationConfig simulation_config_of_env_args(const nlohmann::json& env_args, const std::string& source);

}  // namespace seil::sim
