#include "seil/eval/policy_runner.h"

#include "seil/nn/precision.h"
#include "seil/nn/sampling.h"

namespace seil::eval {

PolicyRunner::PolicyRunner(std::shared_ptr<nn::PolicyImpl> policy, obs::ObservationConfig observation,
                           FusionOptions fusion, ActionLimits limits, torch::Device device, nn::Precision precision)
    : policy_(std::move(policy)),
      observation_(observation),
      fusion_(fusion),
      limits_(limits),
      device_(device),
      precision_(precision) {}

torch::Tensor PolicyRunner::input(const ObservationImage& image) const {
  const int n = image.size;
  torch::Tensor x = torch::empty({1, 2, n, n});
  std::copy(image.depth_m.begin(), image.depth_m.end(), x.data_ptr<float>());
  x[0][1].fill_(image.holding);
  return x.to(device_);
}

Action PolicyRunner::act(const PointCloud& cloud, const RobotState& robot) const {
  torch::NoGradGuard no_grad;
  const nn::PrecisionScope scope(precision_, device_);
  const torch::Tensor x = nn::to_input_layout(input(obs::project(cloud, robot, observation_)), precision_);
  const torch::Tensor a = policy_->act(x).to(torch::kCPU, torch::kFloat32).contiguous();
  NormalizedAction u;
  for (int i = 0; i < 5; ++i) u[i] = a[0][i].item<float>();
  return denormalize(u, limits_);
}

void PolicyRunner::begin_episode(std::uint64_t seed) const { nn::seed_sampling(seed); }

Action PolicyRunner::operator()(const Observation& observation) const {
  return act(state_cloud(observation, fusion_), observation.robot);
}

}  // namespace seil::eval
