#include "seil/serve/policy_service.h"

#include "seil/core/stopwatch.h"
#include "seil/nn/precision.h"

namespace seil::serve {

PolicyService::PolicyService(train::LoadedCheckpoint checkpoint, std::optional<sensors::SensorFusion> fusion,
                             torch::Device device)
    : checkpoint_(std::move(checkpoint)), fusion_(std::move(fusion)) {
  checkpoint_.policy->eval();
  const train::TrainConfig& c = checkpoint_.meta.config;
  runner_ = std::make_unique<eval::PolicyRunner>(checkpoint_.policy, c.buffer.observation, c.buffer.fusion,
                                                 checkpoint_.meta.limits, device, c.precision);
  const obs::ObservationConfig& obs = c.buffer.observation;
  nlohmann::json cameras = nlohmann::json::array();
  if (fusion_) {
    for (const sensors::CameraCalibration& k : fusion_->cameras().cameras)
      cameras.push_back({{"name", k.name},
                         {"width", k.width},
                         {"height", k.height},
                         {"dtype", "<u2"},
                         {"depth_scale_m", k.depth_scale_m}});
  }
  metadata_ = {
      {"server", "seil"},
      {"protocol_version", 1},
      {"method", c.method},
      {"protocol", c.protocol},
      {"task", checkpoint_.meta.task},
      {"step", checkpoint_.meta.step},
      // The frame of a request's pose and cloud: "base" when the server holds the robot's
      // calibration (it shifts them into the world frame as `seil import` does).
      {"frame", fusion_ ? "base" : "world"},
      {"inputs", fusion_ ? nlohmann::json::array({"cloud", "depth"}) : nlohmann::json::array({"cloud"})},
      {"cameras", cameras},
      {"observation", {{"size_px", obs.size_px}, {"extent_m", obs.extent_m}}},
      {"action_limits", {{"dpos_m", checkpoint_.meta.limits.dpos_m}, {"drot_rad", checkpoint_.meta.limits.drot_rad}}},
      // What a simulator acting as the robot needs to fuse its cameras and skip the demonstrated
      // initial states as the in-process evaluation does (`seil eval --server`).
      {"fusion", {{"drop_gripper", c.buffer.fusion.drop_gripper}, {"max_height_m", c.buffer.fusion.max_height_m}}},
      {"demo_seeds", checkpoint_.meta.demo_seeds},
      {"simulation", checkpoint_.meta.simulation},
  };
}

Reply PolicyService::act(Request request) const {
  Reply reply;
  RobotState robot = request.robot;
  PointCloud shifted;
  const PointCloud* cloud = &request.cloud;
  if (fusion_) robot = fusion_->to_world(request.robot);
  if (!request.depth.empty()) {
    if (!fusion_)
      throw MessageError("field 'depth': this server has no cameras (start it with --cameras and --workspace)");
    const std::vector<sensors::CameraCalibration>& cameras = fusion_->cameras().cameras;
    std::vector<DepthImage> images;
    images.reserve(cameras.size());
    for (const sensors::CameraCalibration& k : cameras) {
      DepthImage* found = nullptr;
      for (auto& [name, image] : request.depth)
        if (name == k.name) found = &image;
      if (found == nullptr) throw MessageError("field 'depth/" + k.name + "': missing");
      if (found->width != k.width || found->height != k.height) {
        throw MessageError("field 'depth/" + k.name + "': expected shape (" + std::to_string(k.height) + ", " +
                           std::to_string(k.width) + "), got (" + std::to_string(found->height) + ", " +
                           std::to_string(found->width) + ")");
      }
      images.push_back(std::move(*found));
    }
    for (const auto& entry : request.depth) {
      bool known = false;
      for (const sensors::CameraCalibration& k : cameras) known = known || k.name == entry.first;
      if (!known) throw MessageError("field 'depth/" + entry.first + "': no such camera in cameras.json");
    }
    const Stopwatch fusion_clock;
    shifted = fusion_->fuse(images, robot);
    reply.timing.fusion_ms = 1e3 * fusion_clock.seconds();
    cloud = &shifted;
  } else if (fusion_) {
    shifted = request.cloud;
    const Eigen::Isometry3f X_WB = fusion_->X_WB().cast<float>();
    for (Eigen::Vector3f& p : shifted.p_W) p = X_WB * p;
    cloud = &shifted;
  }
  const Stopwatch policy_clock;
  try {
    reply.action = runner_->act(*cloud, robot);
  } catch (const Error& e) {
    throw MessageError(std::string("field '") + (request.depth.empty() ? "cloud" : "depth") + "': " + e.what());
  }
  reply.timing.policy_ms = 1e3 * policy_clock.seconds();
  reply.normalized = normalize(reply.action, checkpoint_.meta.limits);
  return reply;
}

void PolicyService::control(const Control& control) const {
  if (control.kind == "episode_start" && control.has_seed) runner_->begin_episode(control.seed);
}

}  // namespace seil::serve
