#pragma once
// Training one method on one demonstration file: the buffer (TS + augmentation), MSE or
// InfoNCE with Adam, closed-loop evaluation every eval_every steps, best and last
// checkpoints, resuming from OUT/last.ckpt after an interruption. Writes OUT/config.json,
// OUT/metrics.jsonl (losses and evaluations as they happen) and OUT/summary.json
// (train/run_files.h).
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "seil/train/data_parallel.h"
#include "seil/train/run_files.h"
#include "seil/train/train_config.h"

namespace seil::train {

struct TrainRequest {
  TrainConfig config;
  std::string data;                             // demos.h5
  std::string out;                              // the run's folder
  int max_demos = 0;                            // use only the first N demonstrations (0: all)
  int diagnose_every = 0;                       // append OUT/diagnostics.jsonl every N steps (0: never)
  std::function<bool()> should_stop;            // polled every step; true: checkpoint and stop
  std::function<void(const std::string&)> log;  // progress lines
  // One rank of a data-parallel run (train/data_parallel.h); none: this process alone.
  std::optional<ProcessGroupSpec> process_group;
};

// Runs (or resumes) the training; returns the summary written to OUT/summary.json. A stop
// request saves OUT/last.ckpt and throws seil::Error saying how to resume.
TrainSummary train(const TrainRequest& request);

}  // namespace seil::train
