#include "seil/nn/cnn_policy.h"

namespace seil::nn {

ConvTrunkImpl::ConvTrunkImpl(int in_channels, const std::vector<int>& channels, int pooled) : pooled_blocks(pooled) {
  convs = register_module("convs", torch::nn::ModuleList());
  int in = in_channels;
  for (int out : channels) {
    auto conv = torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).padding(1));
    torch::nn::init::xavier_normal_(conv->weight);  // as the reference initialises its convs
    torch::nn::init::zeros_(conv->bias);
    convs->push_back(conv);
    in = out;
  }
}

torch::Tensor ConvTrunkImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < convs->size(); ++i) {
    x = torch::relu(convs[i]->as<torch::nn::Conv2d>()->forward(x));
    if (static_cast<int>(i) < pooled_blocks) x = torch::max_pool2d(x, 2);
  }
  return x;
}

namespace {

std::vector<int> scaled(const std::vector<int>& channels, int n_hidden) {
  std::vector<int> out;
  for (int c : channels) out.push_back(std::max(1, c * n_hidden / 64));
  return out;
}

}  // namespace

CnnPolicyImpl::CnnPolicyImpl(const PolicyConfig& config) : output_(config.output) {
  const std::vector<int> channels = scaled({32, 64, 128, 256, 512}, config.n_hidden);
  trunk_ = register_module("trunk", ConvTrunk(2, channels, 4));
  head_ = register_module("head", torch::nn::Linear(2 * channels.back(), 5));
}

torch::Tensor CnnPolicyImpl::head_output(const torch::Tensor& images) {
  return head_->forward(spatial_soft_argmax(trunk_->forward(images)));
}

torch::Tensor CnnPolicyImpl::act(const torch::Tensor& images) { return action_from_head(head_output(images), output_); }

torch::Tensor CnnPolicyImpl::loss(const torch::Tensor& images, const torch::Tensor& actions) {
  return regression_loss(head_output(images), actions, output_);
}

}  // namespace seil::nn
