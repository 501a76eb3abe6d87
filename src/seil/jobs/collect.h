#pragma once
// `seil collect`: expert demonstrations into DIR/demos.h5 (successful episodes only;
// failures counted), with DIR/config.json and DIR/summary.json.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace seil {

struct CollectOptions {
  std::string task = "block_stacking";
  int episodes = 10;             // successful demonstrations to keep
  std::uint64_t seed = 0;
  std::string out;
  bool video = false;            // DIR/videos/episode_K_{success,failure}.gif
  int camera_resolution = 256;
  int max_attempts = 0;          // 0: 2 * episodes + 10
  int workers = 0;               // expert episodes in parallel threads (0: one per hardware thread)
};

// Runs a collect and returns its summary (also written to OUT/summary.json).
nlohmann::json run_collect(const CollectOptions& options);

}  // namespace seil
