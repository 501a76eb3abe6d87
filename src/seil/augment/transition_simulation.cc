#include "seil/augment/transition_simulation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "seil/augment/gripper_collision.h"
#include "seil/core/error.h"
#include "seil/core/gripper_geometry.h"

namespace seil::augment {

TransitionSimulationConfig TransitionSimulationConfig::reference() {
  TransitionSimulationConfig c;
  c.validity_check = false;
  c.data_balancing = false;
  c.reference_trigger = true;
  c.holding = false;
  c.min_motion = 0.0;
  return c;
}

const char* origin_name(SampleOrigin origin) {
  switch (origin) {
    case SampleOrigin::kExpert:
      return "expert";
    case SampleOrigin::kSimulated:
      return "simulated";
    case SampleOrigin::kBalanced:
      return "balanced";
  }
  return "?";
}

TransitionSimulator::TransitionSimulator(TransitionSimulationConfig config, ActionLimits limits, Workspace workspace)
    : config_(config), limits_(limits), workspace_(workspace) {
  if (config.breadth_n < 0 || config.depth_m < 1 || !(config.sigma >= 0)) {
    throw Error("transition simulation: breadth_n must be >= 0, depth_m >= 1 and sigma >= 0");
  }
}

bool TransitionSimulator::eligible(const Episode& episode, std::size_t t) const {
  return triggered(episode, t) && !is_pause(episode, t);
}

bool TransitionSimulator::triggered(const Episode& episode, std::size_t t) const {
  if (config_.breadth_n == 0 || t >= episode.num_steps()) return false;
  if (!config_.reference_trigger) return true;
  // The reference simulates after appending transition t when t >= 2, the previous state
  // was not holding, and the transition does not end the episode.
  return t >= 2 && !episode.observations[t - 1].robot.holding && t + 1 < episode.num_steps();
}

bool TransitionSimulator::is_pause(const Episode& episode, std::size_t t) const {
  if (config_.min_motion <= 0.0 || t >= episode.num_steps()) return false;
  const NormalizedAction a = normalize(clip_action(episode.actions[t], limits_), limits_);
  for (int i = 1; i < 5; ++i)
    if (std::abs(a[i]) >= config_.min_motion) return false;
  // A gripper event in place (a grasp or a release) is no pause; the first step has no
  // command before it to compare with.
  return t > 0 && episode.actions[t].p_open == episode.actions[t - 1].p_open;
}

Rejection TransitionSimulator::rejection(const PointCloud& near_cloud, const RobotState& robot, const Pose& candidate,
                                         const HeldObject* held) const {
  if (robot.holding && !(config_.holding && held && held->separable)) return Rejection::kHolding;
  if (!workspace_.contains(candidate.position())) return Rejection::kWorkspace;
  if (gripper_collisions(near_cloud, candidate, robot.opening) > 0) return Rejection::kCollision;
  if (robot.holding && !carried_clear(*held, candidate)) return Rejection::kCollision;
  return Rejection::kNone;
}

std::optional<HeldObject> TransitionSimulator::held_object(const Observation& s, const PointCloud& cloud) const {
  if (!s.robot.holding || !config_.holding) return std::nullopt;
  return split_held_object(cloud, s.robot);
}

std::vector<SampleSpec> TransitionSimulator::simulate(const Episode& episode, std::size_t t, const PointCloud& cloud,
                                                      Rng& rng, SimulationCounts* counts) const {
  const std::optional<HeldObject> held =
      eligible(episode, t) && config_.validity_check ? held_object(episode.observations.at(t), cloud) : std::nullopt;
  return simulate(episode, t, cloud, held ? &*held : nullptr, rng, counts);
}

SimulatedStep TransitionSimulator::simulate_with_clouds(const Episode& episode, std::size_t t,
                                                        std::shared_ptr<const PointCloud> cloud, Rng& rng,
                                                        SimulationCounts* counts) const {
  const std::optional<HeldObject> held =
      eligible(episode, t) ? held_object(episode.observations.at(t), *cloud) : std::nullopt;
  SimulatedStep out;
  out.specs = simulate(episode, t, *cloud, held ? &*held : nullptr, rng, counts);
  for (const SampleSpec& spec : out.specs) {
    const bool carried = held && held->separable && spec.origin == SampleOrigin::kSimulated;
    out.clouds.push_back(carried ? std::make_shared<const PointCloud>(carried_to(*held, spec.robot.pose)) : cloud);
  }
  return out;
}

std::vector<SampleSpec> TransitionSimulator::simulate(const Episode& episode, std::size_t t, const PointCloud& cloud,
                                                      const HeldObject* held, Rng& rng,
                                                      SimulationCounts* counts) const {
  const Observation& s = episode.observations.at(t);
  const Observation& s_next = episode.observations.at(t + 1);
  const NormalizedAction a = normalize(clip_action(episode.actions.at(t), limits_), limits_);
  std::vector<SampleSpec> out;
  out.push_back(SampleSpec{static_cast<int>(t), s.robot, a, SampleOrigin::kExpert});
  ++counts->expert;
  if (!eligible(episode, t)) {
    counts->pauses += triggered(episode, t);  // a step the trigger takes, left alone as a pause
    return out;
  }

  // Only points within reach of the simulated poses can collide with the gripper: each
  // simulated step moves at most dpos per axis, and the gripper spans less than its
  // palm's half diagonal around its axis and reaches the palm's top above the tips.
  const double travel = config_.depth_m * limits_.dpos_m;
  const double radius = travel + std::hypot(GripperGeometry::kPalmHalfX_m, GripperGeometry::kPalmHalfY_m) + 0.01;
  const double top = s_next.robot.pose.z + travel + GripperGeometry::kPalmCentreZ_m + GripperGeometry::kPalmHalfZ_m;
  // The held object's own points are carried, not collided with.
  const PointCloud near = points_near(held ? held->rest : cloud, s_next.robot.pose.position(), radius, top);
  const double scale[4] = {limits_.dpos_m, limits_.dpos_m, limits_.dpos_m, limits_.drot_rad};

  for (int j = 0; j < config_.breadth_n; ++j) {
    Pose from = s_next.robot.pose;                                 // p'
    std::array<double, 4> inverse = {-a[1], -a[2], -a[3], -a[4]};  // a^-1 on (x, y, z, yaw)
    for (int k = 0; k < config_.depth_m; ++k) {
      std::array<double, 4> u;
      for (int i = 0; i < 4; ++i) u[i] = std::clamp(inverse[i] + config_.sigma * rng.normal(), -1.0, 1.0);
      Pose candidate{from.x + u[0] * scale[0], from.y + u[1] * scale[1], from.z + u[2] * scale[2],
                     from.yaw + u[3] * scale[3]};
      RobotState robot = s.robot;
      Rejection why = Rejection::kNone;
      if (config_.validity_check) {
        why = rejection(near, robot, candidate, held);
      } else {
        // The reference clips the pose and keeps the unclipped label.
        const Eigen::Vector3d lo(workspace_.lo.x(), workspace_.lo.y(), config_.reference_min_z_m);
        const Eigen::Vector3d p = candidate.position().cwiseMax(lo).cwiseMin(workspace_.hi);
        candidate.x = p.x(), candidate.y = p.y(), candidate.z = p.z();
      }
      if (why != Rejection::kNone) {
        ++counts->rejected;
        counts->rejected_workspace += why == Rejection::kWorkspace;
        counts->rejected_collision += why == Rejection::kCollision;
        counts->rejected_holding += why == Rejection::kHolding;
        if (config_.data_balancing) {
          // Algorithm 1, lines 8-11: the expert pair again, for this and the rest of the chain.
          for (int rest = k; rest < config_.depth_m; ++rest) {
            out.push_back(SampleSpec{static_cast<int>(t), s.robot, a, SampleOrigin::kBalanced});
            ++counts->balanced;
          }
        }
        break;  // a chain cannot continue from an invalid pose
      }
      robot.pose = candidate;
      const NormalizedAction label{a[0], static_cast<float>(-u[0]), static_cast<float>(-u[1]),
                                   static_cast<float>(-u[2]), static_cast<float>(-u[3])};
      out.push_back(SampleSpec{static_cast<int>(t), robot, label, SampleOrigin::kSimulated, j, k});
      ++counts->simulated;
      from = candidate;  // depth: the next simulated state lies one noisy step before this one
      inverse = u;
    }
  }
  return out;
}

}  // namespace seil::augment
