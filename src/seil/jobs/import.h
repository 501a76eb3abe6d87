#pragma once
// `seil import`: recorded episodes (sensors/recording.h) fused step by step with the real
// cameras' pipeline (sensors/sensor_fusion.h) into OUT/demos.h5, the demonstration file
// `seil collect` writes, holding each step's fused cloud; with OUT/config.json and
// OUT/summary.json. As collect, only successful episodes are kept; failures are counted.
#include <cstdint>
#include <string>

#include "seil/data/json_fields.h"

namespace seil::jobs {

struct ImportOptions {
  std::string recording;  // the recording's folder
  std::string cameras;    // cameras.json
  std::string workspace;  // workspace.json
  std::string out;
};

struct ImportSummary {
  std::string task;
  int episodes = 0;  // kept (successful) episodes, the demonstrations
  int recorded = 0, failures = 0;
  long steps = 0;                   // actions in the kept episodes
  double points_per_cloud = 0.0;    // mean over the kept observations
  double fusion_ms_per_step = 0.0;  // mean fusion time of one observation
  double seconds = 0.0;
  std::string file;
  std::uint64_t file_bytes = 0;
};
template <class F>
void fields(ImportSummary& s, F&& f) {
  f("task", s.task);
  f("episodes", s.episodes);
  f("recorded", s.recorded);
  f("failures", s.failures);
  f("steps", s.steps);
  f("points_per_cloud", s.points_per_cloud);
  f("fusion_ms_per_step", s.fusion_ms_per_step);
  f("seconds", s.seconds);
  f("file", s.file);
  f("file_bytes", s.file_bytes);
}
SEIL_JSON_FIELDS(ImportSummary)

// Runs an import and returns its summary (also written to OUT/summary.json). Bad input is a
// seil::Error naming the file, the step and the field; nothing is published then.
ImportSummary run_import(const ImportOptions& options);

}  // namespace seil::jobs
