#pragma once
// `seil collect`: expert demonstrations into DIR/demos.h5 (successful episodes only;
// failures counted), with DIR/config.json and DIR/summary.json.
#include <cstdint>
#include <string>

#include "seil/data/json_fields.h"

namespace seil::jobs {

struct CollectOptions {
  std::string task = "block_stacking";
  int episodes = 10;  // successful demonstrations to keep
  std::uint64_t seed = 0;
  std::string out;
  bool video = false;  // DIR/videos/episode_K_{success,failure}.gif
  int camera_resolution = 256;
  int max_attempts = 0;  // 0: 2 * episodes + 10
  int workers = 0;       // expert episodes in parallel threads (0: one per hardware thread)
  // Also writes the kept episodes as a robot would record them (sensors/simulated_recording.h)
  // into this folder, their depth through sensor_model (a sensor_model.json; empty: its defaults).
  std::string record;
  std::string sensor_model;
};

// OUT/summary.json of a collection.
struct CollectSummary {
  std::string task;
  int episodes = 0, attempts = 0, successes = 0, failures = 0;
  double success_rate = 0.0;       // of the expert's attempts
  double mean_steps = 0.0;         // over all attempts
  double mean_steps_stored = 0.0;  // over the kept demonstrations
  double seconds = 0.0;
  std::string file;
  std::uint64_t file_bytes = 0;
};
template <class F>
void fields(CollectSummary& s, F&& f) {
  f("task", s.task);
  f("episodes", s.episodes);
  f("attempts", s.attempts);
  f("successes", s.successes);
  f("failures", s.failures);
  f("success_rate", s.success_rate);
  f("mean_steps", s.mean_steps);
  f("mean_steps_stored", s.mean_steps_stored);
  f("seconds", s.seconds);
  f("file", s.file);
  f("file_bytes", s.file_bytes);
}
SEIL_JSON_FIELDS(CollectSummary)

// Runs a collect and returns its summary (also written to OUT/summary.json).
CollectSummary run_collect(const CollectOptions& options);

}  // namespace seil::jobs
