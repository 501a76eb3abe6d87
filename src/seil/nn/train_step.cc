#include "seil/nn/train_step.h"

#include "seil/nn/precision.h"

namespace seil::nn {

torch::Tensor train_step(PolicyImpl& policy, torch::optim::Optimizer& optimizer, const torch::Tensor& images,
                         const torch::Tensor& actions, const std::string& precision) {
  const torch::Tensor x = to_input_layout(images, precision);
  optimizer.zero_grad();
  torch::Tensor loss;
  {
    const PrecisionScope scope(precision, images.device());
    loss = policy.loss(x, actions).to(torch::kFloat32);
  }
  loss.backward();
  optimizer.step();
  return loss.detach();
}

void set_lr(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

}  // namespace seil::nn
