#include "seil/nn/train_step.h"

#include <vector>

#include "seil/nn/d4_layers.h"
#include "seil/nn/precision.h"

namespace seil::nn {

torch::Tensor train_step(PolicyImpl& policy, torch::optim::Optimizer& optimizer, const torch::Tensor& images,
                         const torch::Tensor& actions, Precision precision,
                         const std::function<void()>& before_update) {
  const torch::Tensor x = to_input_layout(images, precision);
  optimizer.zero_grad();
  torch::Tensor loss;
  {
    const PrecisionScope scope(precision, images.device());
    loss = policy.loss(x, actions).to(torch::kFloat32);
  }
  loss.backward();
  if (before_update) before_update();
  optimizer.step();
  return loss.detach();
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
