#pragma once
// Transition Simulation (Algorithm 1 of the paper). From an expert transition
// T = (s, a, s'), with s = (C, p, r): draw a~^-1 = a^-1 + eps (eps ~ N(0, sigma) on the
// pose components, normalised units), put the gripper at p~ = p' + a~^-1 and label it with
// a~ = (lambda, -(a~^-1)), the exact move back to p'. Depth m chains further steps back
// from p~; breadth n restarts from p'. Only poses are simulated here: the buffer renders
// each simulated state as Pi(C, p~) from the real step's cloud (with a held object carried
// to p~: augment/held_object.h).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "seil/augment/held_object.h"
#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/core/point_cloud.h"
#include "seil/core/pose.h"
#include "seil/core/rng.h"

namespace seil::augment {

struct TransitionSimulationConfig {
  int breadth_n = 4;
  int depth_m = 1;
  double sigma = 0.4;          // noise std in normalised action units (x, y, z, yaw)
  bool validity_check = true;  // the paper's check: in the workspace, fingers free, not holding
  bool data_balancing = true;  // an invalid sample is replaced by a copy of the expert pair
  // Simulate steps with an object in hand too, carrying its points with the gripper
  // (augment/held_object.h), where the paper's check refuses every holding step: without
  // them, a policy that strays from the demonstrated carrying height has never seen the way
  // back (docs/method.md, "Transition Simulation").
  bool holding = true;
  // A pause, a step that moves less than this on every pose axis (normalised units) and keeps
  // the gripper's command, is not simulated (0: every step is). Its simulated states would
  // all be labelled "back to p'", where the next step's, drawn about the same pose, say "on":
  // a policy fit to both stops halfway between (docs/method.md, "Transition Simulation").
  double min_motion = 0.2;
  bool reference_trigger =
      false;  // simulate only where the reference code does (t >= 2, s_{t-1} not holding, not last)
  double reference_min_z_m = 0.08;  // the reference's z clip, used when validity_check is off

  // The reference code as it runs (docs/method.md, "Transition Simulation"): no validity
  // check (clipped poses kept with unchanged labels), no data balancing, its trigger, and
  // nothing carried.
  static TransitionSimulationConfig reference();
};

// Why the validity check refuses a simulated pose, one counter each in SimulationCounts.
enum class Rejection { kNone, kHolding, kWorkspace, kCollision };

enum class SampleOrigin : std::uint8_t { kExpert = 0, kSimulated = 1, kBalanced = 2 };
const char* origin_name(SampleOrigin origin);

// One (state, label) pair before rendering: the robot state to render the step's cloud
// from, and the normalised action the policy should output there.
struct SampleSpec {
  int step = 0;      // index t of the real transition (its cloud is that of s_t)
  RobotState robot;  // pose p~ (or p for expert and balanced copies), opening, holding
  NormalizedAction action{};
  SampleOrigin origin = SampleOrigin::kExpert;
  int chain = -1;  // breadth index j of a simulated sample (-1 otherwise)
  int depth = -1;  // depth index k of a simulated sample
};

// A step's samples and the cloud each sees: the step's own, except a simulated sample with
// an object in hand, which sees the held object carried to its pose (`holding`). The one
// rule by which TS samples are rendered (the training buffer, the Python API, the benchmark).
struct SimulatedStep {
  std::vector<SampleSpec> specs;
  std::vector<std::shared_ptr<const PointCloud>> clouds;  // clouds[i]: what specs[i] sees
};

struct SimulationCounts {
  int expert = 0, simulated = 0, balanced = 0, rejected = 0;
  int pauses = 0;  // expert steps not simulated for being pauses
  int rejected_workspace = 0, rejected_collision = 0, rejected_holding = 0;
};

class TransitionSimulator {
 public:
  TransitionSimulator(TransitionSimulationConfig config, ActionLimits limits, Workspace workspace);

  const TransitionSimulationConfig& config() const { return config_; }

  // Whether step t of an episode is simulated at all (the trigger rule, and no pause).
  bool eligible(const Episode& episode, std::size_t t) const;
  // Whether step t is a pause (min_motion).
  bool is_pause(const Episode& episode, std::size_t t) const;

  // The samples of transition t: the expert pair first, then the n x m simulated (or
  // balanced) ones, none where the step is not eligible (a pause, or outside the trigger).
  // `cloud` is s_t's fused cloud; counts accumulate.
  std::vector<SampleSpec> simulate(const Episode& episode, std::size_t t, const PointCloud& cloud, Rng& rng,
                                   SimulationCounts* counts) const;
  // The same samples (the same draws from `rng`) with the clouds they are rendered from; the
  // held object is split from `cloud` once, for the check and the rendering alike.
  SimulatedStep simulate_with_clouds(const Episode& episode, std::size_t t, std::shared_ptr<const PointCloud> cloud,
                                     Rng& rng, SimulationCounts* counts) const;

  // Why a pose is not a valid simulated state (kNone: it is valid). `held` is the split of
  // the step's cloud when the robot holds something and `holding` is on; `near_cloud` is
  // then the nearby part of its rest.
  Rejection rejection(const PointCloud& near_cloud, const RobotState& robot, const Pose& candidate,
                      const HeldObject* held = nullptr) const;

 private:
  // The trigger rule alone: breadth, the step's range and the reference's rule.
  bool triggered(const Episode& episode, std::size_t t) const;
  std::vector<SampleSpec> simulate(const Episode& episode, std::size_t t, const PointCloud& cloud,
                                   const HeldObject* held, Rng& rng, SimulationCounts* counts) const;
  // The split of step t's cloud where its samples carry an object (nullopt elsewhere).
  std::optional<HeldObject> held_object(const Observation& s, const PointCloud& cloud) const;

  TransitionSimulationConfig config_;
  ActionLimits limits_;
  Workspace workspace_;
};

}  // namespace seil::augment
