#include "seil/nn/train_step.h"

#include <stdexcept>
#include <string>
#include <vector>

#include "seil/nn/d4_layers.h"
#include "seil/nn/precision.h"

namespace seil::nn {

torch::Tensor train_step(PolicyImpl& policy, torch::optim::Optimizer& optimizer, const torch::Tensor& images,
                         const torch::Tensor& actions, Precision precision, const std::function<void()>& before_update,
                         int shards) {
  const std::int64_t n = images.size(0);
  if (shards < 1 || n % shards != 0) {
    throw std::invalid_argument("train_step: a batch of " + std::to_string(n) + " does not split into " +
                                std::to_string(shards) + " shards");
  }
  optimizer.zero_grad();
  torch::Tensor loss;
  for (int s = 0; s < shards; ++s) {
    const std::int64_t begin = n * s / shards, size = n / shards;
    // Each shard in the input layout of its own, as a process holding only that shard makes it.
    const torch::Tensor x = to_input_layout(shards == 1 ? images : images.narrow(0, begin, size), precision);
    torch::Tensor shard_loss;
    {
      const PrecisionScope scope(precision, images.device());
      shard_loss = policy.loss(x, shards == 1 ? actions : actions.narrow(0, begin, size)).to(torch::kFloat32);
    }
    shard_loss.backward();
    loss = s == 0 ? shard_loss.detach() : loss + shard_loss.detach();
  }
  if (before_update) before_update();
  if (shards > 1) {
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : policy.parameters()) {
      if (p.mutable_grad().defined()) p.mutable_grad().div_(shards);
    }
    loss = loss / shards;
  }
  optimizer.step();
  return loss;
}

int recompute_norm_statistics(PolicyImpl& policy,
                              const std::function<std::pair<torch::Tensor, torch::Tensor>()>& next_batch, int batches,
                              Precision precision) {
  std::vector<FieldBatchNormImpl*> norms;
  for (const auto& m : policy.modules(/*include_self=*/false)) {
    if (auto* norm = dynamic_cast<FieldBatchNormImpl*>(m.get())) norms.push_back(norm);
  }
  if (norms.empty() || batches < 1) return 0;
  const bool was_training = policy.is_training();
  policy.train();
  for (FieldBatchNormImpl* norm : norms) norm->begin_precise_statistics();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < batches; ++i) {
      const auto [images, actions] = next_batch();
      const PrecisionScope scope(precision, images.device());
      (void)policy.loss(to_input_layout(images, precision), actions);
    }
  }
  for (FieldBatchNormImpl* norm : norms) norm->end_precise_statistics();
  if (!was_training) policy.eval();
  return static_cast<int>(norms.size());
}

void set_lr(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

}  // namespace seil::nn
