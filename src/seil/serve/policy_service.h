#pragma once
// What the policy server does with a decoded request, apart from the network: the robot's state
// (and cloud) moved into the world frame, depth images fused exactly as `seil import` fuses them,
// and the same PolicyRunner the in-process evaluation calls. One model in memory, called from one
// thread at a time.
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "seil/eval/policy_runner.h"
#include "seil/sensors/sensor_fusion.h"
#include "seil/serve/messages.h"
#include "seil/train/checkpoint.h"

namespace seil::serve {

class PolicyService {
 public:
  // `fusion`: the robot's calibration; without one, requests must carry a cloud in the world frame.
  PolicyService(train::LoadedCheckpoint checkpoint, std::optional<sensors::SensorFusion> fusion, torch::Device device);

  // The map sent to every client on connect (docs/robot.md, "Serving").
  const nlohmann::json& metadata() const { return metadata_; }
  // Throws MessageError naming the field for content the policy cannot take (a camera missing,
  // an image of the wrong size, depth without a calibration).
  Reply act(Request request) const;
  void control(const Control& control) const;

 private:
  train::LoadedCheckpoint checkpoint_;
  std::optional<sensors::SensorFusion> fusion_;
  std::unique_ptr<eval::PolicyRunner> runner_;
  nlohmann::json metadata_;
};

}  // namespace seil::serve
