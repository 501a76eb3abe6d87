#pragma once
// Everything a training run uses, in one struct with defaults, written to config.json
// beside the run and inside every checkpoint, and read back from JSON (`--config`).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "seil/data/training_buffer.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"
#include "seil/train/methods.h"

namespace seil::train {

struct TrainConfig {
  std::string method = "seil";   // a row of methods() (train/methods.h)
  std::string protocol = "cpu";  // cpu or paper (apply_protocol)
  int steps = 2000;
  int batch_size = 64;
  // The batch's gradient as the sum of this many equal shards' gradients, computed one after
  // another (gradient accumulation), then divided by their number. A run over N processes
  // computes max(this, N) shards, N of them at once: a one-process run with 2 shards takes
  // bit for bit the steps of a two-process run (docs/cluster.md).
  int gradient_shards = 1;
  double lr = 1e-3;
  double weight_decay = 1e-5;
  int lr_step_every = 0;  // StepLR period in steps (0: constant); the implicit policy uses 100
  double lr_gamma = 0.99;
  // Steps of linear learning-rate warm-up, from lr / lr_warmup to lr (0: none). Adam's first
  // steps move every weight by about lr whatever its gradient: the collapse probe's
  // early-dying seed (docs/results.md) is one such start.
  int lr_warmup = 0;
  int eval_every = 500;
  // Before each evaluation and checkpoint, the field norms' running statistics recomputed at
  // the current weights from this many training batches (0: the momentum average as trained).
  // The momentum average lags behind moving weights, and the evaluations swing with it
  // (docs/results.md, "SEIL on every seed"). The weights are the same either way.
  int norm_statistics_batches = 0;
  int eval_episodes = 20;
  std::uint64_t seed = 0;
  std::uint64_t eval_seed = 1000003;  // evaluation initial states: derived from this, disjoint from the demos'
  int threads = 2;
  std::string device = "cpu";
  nn::Precision precision = nn::Precision::kFp32;  // the cpu protocol trains in bf16
  int log_every = 50;
  nn::PolicyConfig policy;
  data::BufferConfig buffer;
};

// The method's row (train/methods.h): its architecture, TS, and its own settings, applied on
// top of the protocol's numbers.
void apply_method(const std::string& method, TrainConfig* config);
// The protocol's numbers: image size, width, batch, steps, evaluations.
void apply_protocol(const std::string& protocol, TrainConfig* config);
// method + protocol from scratch: what `seil train --method M --protocol P` starts from.
TrainConfig make_train_config(const std::string& method, const std::string& protocol);

// The learning rate of update number `step` (0-based): the warm-up, then StepLR's decay.
double learning_rate_at(const TrainConfig& config, int step);

nlohmann::json to_json(const TrainConfig& config);
// Reads a config written by to_json (or a partial one: missing keys keep `base`'s values);
// throws seil::Error naming `source` and the bad field.
TrainConfig train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source);
// Every setting within its range (steps and batch positive, threads at least 1, a device
// libtorch can name, ...); throws seil::Error naming `source`, the field and its value.
void check_train_config(const TrainConfig& config, const std::string& source);
// A whole configuration this program saved (a run's config.json, a checkpoint's meta): a field
// added since it was written takes the value the program used before the field existed, not
// `base`'s, so an old run is not mistaken for one made with today's default.
TrainConfig saved_train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source);

// docs/config.md: every setting with its defaults under both protocols, its range and what it
// does, and what each method sets differently.
std::string settings_reference_markdown();

const std::vector<std::string>& protocol_names();

// The JSON path of the first setting in which two configs differ that changes what a run
// learns ("" if none): steps (a run may be extended), log_every, threads and device do not.
// A resume, and an experiment's reuse of a finished run, need it empty.
std::string config_mismatch(const TrainConfig& saved, const TrainConfig& now);

}  // namespace seil::train
