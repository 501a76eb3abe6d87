#pragma once
// Self-contained checkpoints: the weights, the full training config (so the policy, its
// group, the observation settings and the buffer can be rebuilt from the file alone), the
// action limits, the task, the demonstrations' seeds, the step, the evaluations so far, and for resuming, the
// optimiser and both random streams. Written atomically (PATH.partial, then rename).
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "seil/core/action.h"
#include "seil/nn/policy.h"
#include "seil/train/run_files.h"
#include "seil/train/train_config.h"

namespace seil::train {

inline constexpr int kCheckpointFormatVersion = 1;

struct CheckpointMeta {
  TrainConfig config;
  ActionLimits limits;
  std::string task;
  std::string data;                       // the demonstration file it was trained on
  std::vector<std::uint64_t> demo_seeds;  // of the demonstrations it was trained on, in order (empty: not recorded)
  nlohmann::json simulation;              // the simulation (cameras, workspace, gripper) of the demonstrations
  int step = 0;                           // gradient steps taken
  std::vector<EvalRecord> evals;          // in step order
  double best_success_rate = -1.0;
  int best_step = -1;
  std::string batch_rng_state;  // seil::Rng::state() of the batch stream
  double train_seconds = 0.0;   // wall time of the run so far, evaluations included, over all resumes
};

void save_checkpoint(const std::string& path, const CheckpointMeta& meta, nn::PolicyImpl& policy,
                     torch::optim::Optimizer* optimizer);

struct LoadedCheckpoint {
  CheckpointMeta meta;
  std::shared_ptr<nn::PolicyImpl> policy;
  // Present when saved with one. Not std::optional: the archive's copy constructor is declared
  // deleted with a non-const parameter, which clang rejects inside libstdc++'s optional.
  std::unique_ptr<torch::serialize::InputArchive> optimizer;
  torch::Tensor torch_rng_state;  // the CPU generator, when saved
};

// Throws seil::Error naming the file for a missing, damaged, foreign or mismatched checkpoint.
LoadedCheckpoint load_checkpoint(const std::string& path, torch::Device device);

nlohmann::json checkpoint_meta_json(const CheckpointMeta& meta);

// The state of torch's default CPU generator (the implicit policy's negatives and samples).
torch::Tensor torch_rng_state();
void set_torch_rng_state(const torch::Tensor& state);

}  // namespace seil::train
