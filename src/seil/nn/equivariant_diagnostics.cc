#include "seil/nn/equivariant_diagnostics.h"

namespace seil::nn {
namespace {

// B x F*|G| [x H x W] -> B x F x 2 x 4 x (H*W): reflection and rotation indices apart.
torch::Tensor by_element(const GroupSpec& group, const torch::Tensor& fields) {
  const int64_t n = group.order();
  TORCH_CHECK((fields.dim() == 2 || fields.dim() == 4) && fields.size(1) % n == 0, "regular fields must be B x fields*",
              n, " [x H x W], got ", fields.sizes());
  const int64_t pixels = fields.dim() == 4 ? fields.size(2) * fields.size(3) : 1;
  return fields.to(torch::kFloat64).reshape({fields.size(0), fields.size(1) / n, n / 4, 4, pixels});
}

}  // namespace

torch::Tensor standard_part(const GroupSpec& group, const torch::Tensor& fields) {
  const torch::Tensor v = by_element(group, fields);
  return ((v - torch::roll(v, {-2}, {3})) / 2).reshape(fields.sizes());
}

IsotypicEnergy isotypic_energy(const GroupSpec& group, const torch::Tensor& fields) {
  const torch::Tensor v = by_element(group, fields);
  IsotypicEnergy e;
  e.total = v.square().sum().item<double>();
  e.orientation = (v - v.mean({2, 3}, /*keepdim=*/true)).square().sum().item<double>();
  e.standard = ((v - torch::roll(v, {-2}, {3})) / 2).square().sum().item<double>();
  return e;
}

double asymmetric_share(const GroupSpec& group, const torch::Tensor& fields) {
  const torch::Tensor x = fields.to(torch::kFloat64);
  torch::Tensor average = torch::zeros_like(x);
  for (int e = 0; e < group.order(); ++e) average += transform_regular(group, e, x);
  average /= group.order();
  const double total = x.square().sum().item<double>();
  return total > 0 ? (x - average).square().sum().item<double>() / total : 0.0;
}

EquivariantDiagnostics diagnose(EquivariantPolicyImpl& net, const torch::Tensor& images, const torch::Tensor& actions,
                                const std::function<torch::Tensor(const torch::Tensor&)>& regressed) {
  torch::NoGradGuard no_grad;
  EquivariantDiagnostics d;
  const GroupSpec& group = net.group();
  const torch::Tensor features = net.features(images, [&](std::size_t, const torch::Tensor& h) {
    StageActivity s;
    const torch::Tensor live = h.ne(0);
    s.zero_share = 1.0 - live.to(torch::kFloat64).mean().item<double>();
    s.dead_channels = 1.0 - live.any(3).any(2).any(0).to(torch::kFloat64).mean().item<double>();
    s.energy = isotypic_energy(group, h);
    s.asymmetric_share = asymmetric_share(group, h);
    d.stages.push_back(s);
  });
  d.features = isotypic_energy(group, features.flatten(1));
  d.feature_rms = features.to(torch::kFloat64).square().mean().sqrt().item<double>();
  const torch::Tensor z = net.head->forward(features).to(torch::kFloat64);
  const torch::Tensor per_dim = (regressed(z) - actions.to(torch::kFloat64)).square().mean(0);
  for (int i = 0; i < 5; ++i) d.loss_per_dim[i] = per_dim[i].item<double>();
  return d;
}

HeadGradients head_gradients(ActionHeadImpl& head) {
  HeadGradients g;
  if (head.vector_weight.grad().defined()) g.vector = head.vector_weight.grad().norm().item<double>();
  if (head.scalar_weight.grad().defined()) {
    const torch::Tensor rows = head.scalar_weight.grad().norm(2, {1});
    for (int i = 0; i < 3; ++i) g.scalar[i] = rows[i].item<double>();
  }
  return g;
}

}  // namespace seil::nn
