#pragma once
// `seil eval (--checkpoint FILE | --policy random --task T) --episodes N --seed S --out DIR [--video]
//  [--workers W]`
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace seil {

struct EvalRunOptions {
  std::string checkpoint;
  std::string policy;   // "random" for the uniformly random floor
  std::string task;     // with --policy random
  int episodes = 50;
  std::uint64_t seed = 2000003;
  std::string out;
  bool video = false;
  std::string device = "cpu";
  int workers = 0;  // episodes in parallel threads (0: one per hardware thread)
};

nlohmann::json run_eval(const EvalRunOptions& options);

}  // namespace seil
