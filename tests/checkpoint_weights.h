#pragma once
// A checkpoint's policy weights as one flat tensor, for comparing two runs exactly.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "seil/train/checkpoint.h"

namespace seil::test {

inline torch::Tensor flat_weights(const std::string& checkpoint) {
  const train::LoadedCheckpoint loaded = train::load_checkpoint(checkpoint, torch::kCPU);
  std::vector<torch::Tensor> all;
  for (const auto& p : loaded.policy->parameters()) all.push_back(p.detach().flatten());
  return torch::cat(all);
}

}  // namespace seil::test
