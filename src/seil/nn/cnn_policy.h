#pragma once
// CNN BC (the reference code's `Actor`, docs/method.md): 3x3 convolutions
// 32-64-128-256-512 (scaled by n_hidden / 64) with ReLU and 2x2 max pools after the first
// four, a spatial soft-argmax, Linear(2C, 5), then PolicyConfig::output (tanh in the
// reference). Trained with MSE.
#include "seil/nn/policy.h"

namespace seil::nn {

// The reference's convolution trunk shared by the CNN policy and the implicit policy's
// energy model: `blocks` 3x3 conv + ReLU (+ pool) stages.
struct ConvTrunkImpl : torch::nn::Module {
  ConvTrunkImpl(int in_channels, const std::vector<int>& channels, int pooled_blocks);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::ModuleList convs;
  int pooled_blocks;
};
TORCH_MODULE(ConvTrunk);

class CnnPolicyImpl : public PolicyImpl {
 public:
  explicit CnnPolicyImpl(const PolicyConfig& config);
  // The head's output before PolicyConfig::output.
  torch::Tensor head_output(const torch::Tensor& images);
  torch::Tensor act(const torch::Tensor& images) override;
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& actions) override;

 private:
  HeadOutput output_;
  ConvTrunk trunk_{nullptr};
  torch::nn::Linear head_{nullptr};
};

}  // namespace seil::nn
