#pragma once
// `seil experiment --grid FILE --out DIR [--parallel P] [--limit N] [--reuse OTHER]...
// [--aggregate-only]`: every run of the grid in its own folder under DIR/runs,
// demonstrations under DIR/data, then DIR/results.csv, DIR/table.md and DIR/plots/*.png.
// Resumable: finished runs are skipped, an interrupted one resumes from its last
// checkpoint. A run that another experiment folder OTHER has already finished with the same
// task, demonstrations and settings is copied from there instead of trained again.
//
// The local backend runs the jobs in a process pool on this machine; the Slurm backend
// (experiment/slurm_backend.h) submits the same jobs as job arrays and returns, or with
// `wait` follows them to the end and aggregates.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seil/core/enum_names.h"

namespace seil::experiment {

enum class Backend { kLocal, kSlurm };
const std::vector<EnumName<Backend>>& enum_names(Backend);

struct ExperimentOptions {
  std::string grid;
  std::string out;
  int parallel = 0;  // runs at once (0: the grid's "parallel")
  int limit = 0;     // start at most N runs in this invocation (0: all)
  bool aggregate_only = false;
  std::vector<std::string> reuse;  // other experiment folders whose finished runs may be copied
  Backend backend = Backend::kLocal;
  std::string slurm_args;  // more sbatch flags (--partition=..., --time=...)
  bool wait = false;       // slurm: follow the jobs to the end, then aggregate here
};

nlohmann::json run_experiment(const ExperimentOptions& options);

// Each run's state: its folder's (done, partial, pending) and, for a grid submitted to Slurm,
// the queue's (PENDING, RUNNING, ...). Prints a line per run; reads, writes nothing.
nlohmann::json experiment_status(const ExperimentOptions& options);

}  // namespace seil::experiment
