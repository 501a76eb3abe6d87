#pragma once
// A trained policy as a robot uses it: the observation (fused cloud of the camera frames,
// gripper pose, holding flag) in, a metric action out. The evaluator and a robot's policy
// server call the same object, so the policy sees exactly what a robot would see.
#include <cstdint>
#include <memory>
#include <string>

#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"
#include "seil/obs/projection.h"

namespace seil::eval {

class PolicyRunner {
 public:
  PolicyRunner(std::shared_ptr<nn::PolicyImpl> policy, obs::ObservationConfig observation, FusionOptions fusion,
               ActionLimits limits, torch::Device device, nn::Precision precision = nn::Precision::kFp32);

  Action operator()(const Observation& observation) const;
  // Seeds this thread's action sampling for an episode (stochastic policies: implicit BC),
  // so that the episode's actions depend on its seed only.
  void begin_episode(std::uint64_t seed) const;
  // The same from an already fused cloud (a real robot's own fusion, or a cached one).
  Action act(const PointCloud& cloud, const RobotState& robot) const;
  // The network input for one observation image: 1 x 2 x H x W on the device.
  torch::Tensor input(const ObservationImage& image) const;

 private:
  std::shared_ptr<nn::PolicyImpl> policy_;
  obs::ObservationConfig observation_;
  FusionOptions fusion_;
  ActionLimits limits_;
  torch::Device device_;
  nn::Precision precision_;
};

}  // namespace seil::eval
