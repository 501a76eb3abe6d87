#pragma once
// The diagnostics record `seil train --diagnose-every N` appends to OUT/diagnostics.jsonl:
// per stage the dead ReLU channels and the orientation-dependent share of the fields, the
// final features' trivial and standard (what dx, dy read) shares, the head's gradient
// norms, the loss per action dimension. Only the equivariant policies have one.
#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "seil/train/train_config.h"

namespace seil::train {

// After a training step on (images, actions): the gradients that step left and a no-grad
// forward of the updated policy on the same batch. Draws no random numbers, so a run trains
// the same weights with or without it. nullopt for a policy that is not equivariant.
std::optional<nlohmann::json> training_diagnostics(nn::PolicyImpl& policy, const torch::Tensor& images,
                                                   const torch::Tensor& actions, const TrainConfig& config, int step);

}  // namespace seil::train
