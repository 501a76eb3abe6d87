#pragma once
// `seil experiment --grid FILE --out DIR [--parallel P] [--limit N] [--reuse OTHER]...
// [--aggregate-only]`: every run of the grid in its own folder under DIR/runs,
// demonstrations under DIR/data, then DIR/results.csv, DIR/table.md and DIR/plots/*.png.
// Resumable: finished runs are skipped, an interrupted one resumes from its last
// checkpoint. A run that another experiment folder OTHER has already finished with the same
// task, demonstrations and settings is copied from there instead of trained again.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace seil {

struct ExperimentOptions {
  std::string grid;
  std::string out;
  int parallel = 0;  // runs at once (0: the grid's "parallel")
  int limit = 0;     // start at most N runs in this invocation (0: all)
  bool aggregate_only = false;
  std::vector<std::string> reuse;  // other experiment folders whose finished runs may be copied
};

nlohmann::json run_experiment(const ExperimentOptions& options);

}  // namespace seil
