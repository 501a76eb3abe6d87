#pragma once
// `seil run [--task T] --out DIR`: the main job on embedded defaults. Collects 10 expert
// demonstrations, trains SEIL with the cpu protocol (evaluating as it goes), then evaluates
// the best checkpoint on 50 fresh episodes and prints the success rate.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace seil {

struct RunOptions {
  std::string task = "block_in_bowl";
  std::string method = "seil";
  std::string protocol = "cpu";
  int demos = 10;
  int eval_episodes = 50;
  std::uint64_t seed = 0;
  int steps = 0;  // 0: the protocol's
  std::string out;
};

nlohmann::json run_main_job(const RunOptions& options);

}  // namespace seil
