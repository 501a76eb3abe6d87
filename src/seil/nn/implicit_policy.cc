#include "seil/nn/implicit_policy.h"

#include "seil/nn/sampling.h"

namespace seil::nn {

ImplicitPolicyImpl::ImplicitPolicyImpl(const PolicyConfig& config) : config_(config) {
  std::vector<int> channels;
  for (int c : {32, 64, 128, 256}) channels.push_back(std::max(1, c * config.n_hidden / 64));
  trunk_ = register_module("trunk", ConvTrunk(2, channels, 4));
  const int f = 2 * channels.back();
  const int hidden = std::max(1, 512 * config.n_hidden / 64);
  hidden_features_ = register_module("hidden_features", torch::nn::Linear(f, hidden));
  hidden_action_ = register_module("hidden_action", torch::nn::Linear(torch::nn::LinearOptions(5, hidden).bias(false)));
  out_ = register_module("out", torch::nn::Linear(hidden, 1));
}

torch::Tensor ImplicitPolicyImpl::features(const torch::Tensor& images) {
  return spatial_soft_argmax(trunk_->forward(images));
}

torch::Tensor ImplicitPolicyImpl::energy(const torch::Tensor& features, const torch::Tensor& actions) {
  // Linear on the concatenation [f, a], computed as W_f f (once per image) + W_a a (per candidate).
  const torch::Tensor h =
      torch::relu(hidden_features_->forward(features).unsqueeze(1) + hidden_action_->forward(actions));
  return out_->forward(h).squeeze(-1);
}

torch::Tensor ImplicitPolicyImpl::loss(const torch::Tensor& images, const torch::Tensor& actions) {
  const int64_t b = images.size(0);
  const double bound = config_.ibc_bound;
  const torch::Tensor negatives = torch::rand({b, config_.ibc_negatives, 5}, actions.options()) * (2 * bound) - bound;
  // The positive at index 0: InfoNCE is cross-entropy over [positive, negatives] with logits -E.
  const torch::Tensor candidates = torch::cat({actions.unsqueeze(1), negatives}, 1);
  const torch::Tensor logits = -energy(features(images), candidates);
  return torch::nn::functional::cross_entropy(logits, torch::zeros({b}, actions.options().dtype(torch::kLong)));
}

torch::Tensor ImplicitPolicyImpl::optimise(const std::function<torch::Tensor(const torch::Tensor&)>& energy_of,
                                           int batch, const PolicyConfig& c, const torch::TensorOptions& options) {
  const int n = c.ibc_samples;
  torch::Tensor samples = sampling_rand({batch, n, 5}, options) * (2 * c.ibc_bound) - c.ibc_bound;
  double noise = c.ibc_noise;
  for (int i = 0; i < c.ibc_iterations; ++i) {
    const torch::Tensor probs = torch::softmax(-energy_of(samples), 1);
    const torch::Tensor idx = sampling_multinomial(probs, n);
    samples = torch::gather(samples, 1, idx.unsqueeze(-1).expand({batch, n, 5}));
    samples = (samples + noise * sampling_randn(samples.sizes(), samples.options())).clamp(-c.ibc_bound, c.ibc_bound);
    noise *= 0.5;
  }
  const torch::Tensor best = torch::softmax(-energy_of(samples), 1).argmax(1);
  return torch::gather(samples, 1, best.view({batch, 1, 1}).expand({batch, 1, 5})).squeeze(1);
}

torch::Tensor ImplicitPolicyImpl::act(const torch::Tensor& images) {
  torch::NoGradGuard no_grad;
  const torch::Tensor f = features(images);
  const torch::Tensor a =
      optimise([this, &f](const torch::Tensor& s) { return energy(f, s); }, images.size(0), config_, images.options());
  // The optimiser may return up to +-1.1 (as the reference); actions are [-1, 1].
  return a.clamp(-1.0, 1.0);
}

}  // namespace seil::nn
