#pragma once
// Implicit BC (the reference code's, docs/method.md): an energy model E(image, action) with the
// reference's trunk (32-64-128-256 convs, each pooled, spatial soft-argmax) and an MLP on
// [features, action] -> 512 (ReLU) -> 1. Trained with InfoNCE against uniform negatives in
// [-1.1, 1.1]^5; acts by derivative-free optimisation (sample, softmax(-E), resample,
// shrinking Gaussian noise).
#include "seil/nn/cnn_policy.h"

namespace seil::nn {

class ImplicitPolicyImpl : public PolicyImpl {
 public:
  explicit ImplicitPolicyImpl(const PolicyConfig& config);

  // Image features, B x F (computed once per image, then shared by all candidate actions).
  torch::Tensor features(const torch::Tensor& images);
  // Energies of K candidate actions per image: features B x F, actions B x K x 5 -> B x K.
  torch::Tensor energy(const torch::Tensor& features, const torch::Tensor& actions);

  torch::Tensor act(const torch::Tensor& images) override;
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& actions) override;

  // The derivative-free optimiser on any energy function (exposed for tests).
  static torch::Tensor optimise(const std::function<torch::Tensor(const torch::Tensor&)>& energy_of, int batch,
                                const PolicyConfig& config, const torch::TensorOptions& options);

 private:
  PolicyConfig config_;
  ConvTrunk trunk_{nullptr};
  torch::nn::Linear hidden_features_{nullptr};  // the first MLP layer, split: W [f; a] = W_f f + W_a a
  torch::nn::Linear hidden_action_{nullptr};
  torch::nn::Linear out_{nullptr};
};

}  // namespace seil::nn
