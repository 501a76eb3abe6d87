#include "seil/train/training_diagnostics.h"

#include "seil/nn/equivariant_diagnostics.h"
#include "seil/nn/precision.h"

namespace seil::train {
namespace {

nlohmann::json energy_json(const nn::IsotypicEnergy& e) {
  return {{"orientation_share", e.orientation_share()}, {"standard_share", e.standard_share()}};
}

}  // namespace

std::optional<nlohmann::json> training_diagnostics(nn::PolicyImpl& policy, const torch::Tensor& images,
                                                   const torch::Tensor& actions, const TrainConfig& config, int step) {
  nn::EquivariantPolicyImpl* net = nn::equivariant_network(policy);
  if (net == nullptr) return std::nullopt;
  const nn::HeadGradients grads = nn::head_gradients(*net->head);
  nn::EquivariantDiagnostics d;
  {
    const nn::PrecisionScope scope(config.precision, images.device());
    const nn::HeadOutput output = config.policy.output;
    d = nn::diagnose(*net, nn::to_input_layout(images, config.precision), actions,
                     [output](const torch::Tensor& z) { return nn::regressed_output(z, output); });
  }
  nlohmann::json stages = nlohmann::json::array();
  for (const nn::StageActivity& s : d.stages) {
    nlohmann::json j = energy_json(s.energy);
    j["dead_channels"] = s.dead_channels;
    j["zero_share"] = s.zero_share;
    j["asymmetric_share"] = s.asymmetric_share;
    stages.push_back(j);
  }
  nlohmann::json features = energy_json(d.features);
  features["rms"] = d.feature_rms;
  return nlohmann::json{
      {"step", step},
      {"stages", stages},
      {"features", features},
      {"head_grad",
       {{"vector", grads.vector}, {"p_open", grads.scalar[0]}, {"dz", grads.scalar[1]}, {"dyaw", grads.scalar[2]}}},
      {"loss",
       {{"p_open", d.loss_per_dim[0]},
        {"dx", d.loss_per_dim[1]},
        {"dy", d.loss_per_dim[2]},
        {"dz", d.loss_per_dim[3]},
        {"dyaw", d.loss_per_dim[4]}}},
  };
}

}  // namespace seil::train
