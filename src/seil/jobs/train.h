#pragma once
// `seil train --data FILE --method M --out DIR [--protocol P] [--config FILE] [--steps K] ...`
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "seil/train/run_files.h"
#include "seil/train/train_config.h"

namespace seil::jobs {

struct TrainOptions {
  std::string data;
  std::string method = "seil";
  std::string protocol = "cpu";
  std::string config_file;  // JSON with any subset of the settings (see OUT/config.json of a run)
  std::string out;
  int steps = 0;                      // 0: the protocol's
  std::optional<std::uint64_t> seed;  // unset: the config's
  int demos = 0;                      // use the first N demonstrations (0: all)
  int eval_episodes = -1;
  int eval_every = 0;
  bool no_rotation_aug = false;
  std::string device;      // empty: the config's (cpu unless a --config file says otherwise)
  int diagnose_every = 0;  // OUT/diagnostics.jsonl every N steps (0: none)
  int nproc = 1;           // processes of one data-parallel run on this machine
};

// What these options describe, from one read of the --config file.
struct TrainSetup {
  train::TrainConfig config;  // method, protocol, file and flags
  int max_demos = 0;          // demonstrations to train on (0: all): --demos, else a run's own config.json's
};
TrainSetup train_setup_of(const TrainOptions& options);
train::TrainSummary run_train(const TrainOptions& options);

}  // namespace seil::jobs
