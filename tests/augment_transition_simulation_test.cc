#include <gtest/gtest.h>

#include "seil/augment/gripper_collision.h"
#include "seil/augment/transition_simulation.h"

namespace seil {
namespace {

// A synthetic episode: the gripper descends in straight steps over a floor; a block of
// points stands at `block_W` (5 cm cube) unless the position is far away.
Episode descending_episode(int steps, int holding_from = 1000) {
  Episode e;
  e.success = true;
  Pose p{0.45, 0.0, 0.15, 0.1};  // low enough that chains of noisy steps back stay below z = 0.25
  for (int t = 0; t <= steps; ++t) {
    Observation o;
    o.robot.pose = p;
    o.robot.opening = 1.0;
    o.robot.holding = t >= holding_from;
    e.observations.push_back(o);
    if (t < steps) {
      const Action a{1.0, 0.01, -0.005, -0.015, 0.05};
      e.actions.push_back(a);
      p = Pose{p.x + a.dx, p.y + a.dy, p.z + a.dz, p.yaw + a.dyaw};
    }
  }
  return e;
}

PointCloud floor_with_block(const Eigen::Vector3d& block_centre_W) {
  PointCloud cloud;
  for (double x = 0.2; x <= 0.7; x += 0.004)
    for (double y = -0.25; y <= 0.25; y += 0.004) cloud.push_back(Eigen::Vector3f(x, y, 0.0f), kSegmentTable);
  for (double x = -0.025; x <= 0.025; x += 0.0025)
    for (double y = -0.025; y <= 0.025; y += 0.0025)
      for (double z = -0.025; z <= 0.025; z += 0.0025)
        cloud.push_back((block_centre_W + Eigen::Vector3d(x, y, z)).cast<float>(), kSegmentObject0);
  return cloud;
}

// The expert's pause before a descent (a 1 mm correction, then 2 cm down): simulating it would
// label every state about p' "stay", against the descent's samples about the same pose.
TEST(TransitionSimulation, APauseIsNotSimulatedAndAGraspInPlaceIs) {
  Episode e = descending_episode(4);
  e.actions[1] = Action{1.0, 0.001, 0.0, 0.0, 0.0};  // a pause: 0.05 of a step, gripper kept
  e.actions[2] = Action{0.0, 0.0, 0.0, 0.0, 0.0};    // closing in place: a grasp, no pause
  for (std::size_t t = 1; t < e.observations.size(); ++t) {
    const Action& a = e.actions[t - 1];
    const Pose& p = e.observations[t - 1].robot.pose;
    e.observations[t].robot.pose = Pose{p.x + a.dx, p.y + a.dy, p.z + a.dz, p.yaw + a.dyaw};
  }
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  for (double min_motion : {0.2, 0.0}) {
    augment::TransitionSimulationConfig config;
    config.min_motion = min_motion;
    const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
    Rng rng(3);
    augment::SimulationCounts counts;
    std::vector<std::size_t> sizes;
    for (std::size_t t = 0; t < e.num_steps(); ++t) sizes.push_back(ts.simulate(e, t, floor, rng, &counts).size());
    EXPECT_EQ(ts.is_pause(e, 1), min_motion > 0);
    EXPECT_FALSE(ts.is_pause(e, 2));
    EXPECT_FALSE(ts.is_pause(e, 0));
    const std::size_t pause_samples = min_motion > 0 ? 1u : 5u;
    EXPECT_EQ(sizes, (std::vector<std::size_t>{5u, pause_samples, 5u, 5u}));
    EXPECT_EQ(counts.pauses, min_motion > 0 ? 1 : 0);
    EXPECT_EQ(counts.expert, 4);
  }
  // Only a step TS would otherwise simulate counts as a pause.
  for (auto [breadth, reference_trigger] : {std::pair{0, false}, std::pair{4, true}}) {
    augment::TransitionSimulationConfig config;
    config.breadth_n = breadth;
    config.reference_trigger = reference_trigger;  // it takes no step before t = 2
    const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
    Rng rng(3);
    augment::SimulationCounts counts;
    EXPECT_EQ(ts.simulate(e, 1, floor, rng, &counts).size(), 1u);
    EXPECT_EQ(counts.pauses, 0);
  }
  // Just above the threshold on one axis is a move.
  e.actions[1].dz = -0.0041;
  EXPECT_FALSE(augment::TransitionSimulator({}, ActionLimits{}, Workspace{}).is_pause(e, 1));
}

TEST(TransitionSimulation, LabelsLeadExactlyBackToTheExpertsNextPose) {
  const Episode e = descending_episode(5);
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  augment::TransitionSimulationConfig config;
  config.depth_m = 3;
  const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
  Rng rng(3);
  augment::SimulationCounts counts;
  const ActionLimits limits;
  for (std::size_t t = 0; t < e.num_steps(); ++t) {
    const std::vector<augment::SampleSpec> specs = ts.simulate(e, t, floor, rng, &counts);
    ASSERT_EQ(specs.size(), 1u + 4u * 3u);
    EXPECT_EQ(specs[0].origin, augment::SampleOrigin::kExpert);
    for (std::size_t i = 1; i < specs.size(); ++i) {
      const augment::SampleSpec& s = specs[i];
      ASSERT_EQ(s.origin, augment::SampleOrigin::kSimulated);
      // The target of depth k is the pose of depth k - 1 of the same chain, or p' at k = 0.
      const Pose target = s.depth == 0 ? e.observations[t + 1].robot.pose : specs[i - 1].robot.pose;
      const Action a = denormalize(s.action, limits);
      EXPECT_NEAR(s.robot.pose.x + a.dx, target.x, 1e-7);
      EXPECT_NEAR(s.robot.pose.y + a.dy, target.y, 1e-7);
      EXPECT_NEAR(s.robot.pose.z + a.dz, target.z, 1e-7);
      EXPECT_NEAR(s.robot.pose.yaw + a.dyaw, target.yaw, 1e-6);
      EXPECT_FLOAT_EQ(s.action[0], 1.0f);  // the expert's gripper command is kept
      for (float u : s.action) EXPECT_LE(std::abs(u), 1.0f);
    }
  }
  EXPECT_EQ(counts.simulated, 5 * 12);
  EXPECT_EQ(counts.rejected, 0);
}

TEST(TransitionSimulation, NoiseIsCentredOnTheInverseActionWithSigma) {
  const Episode e = descending_episode(2);
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  augment::TransitionSimulationConfig config;
  config.breadth_n = 4000;
  const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
  Rng rng(4);
  augment::SimulationCounts counts;
  const std::vector<augment::SampleSpec> specs = ts.simulate(e, 0, floor, rng, &counts);
  // Label = -(a^-1 + eps) = a - eps: mean a, std sigma. On y, a = -0.25: the clip at -1 is
  // 1.9 sigma away and moves the moments by less than 0.01.
  double sum = 0, sq = 0;
  int n = 0;
  for (const auto& s : specs) {
    if (s.origin != augment::SampleOrigin::kSimulated) continue;
    sum += s.action[2];
    sq += s.action[2] * s.action[2];
    ++n;
  }
  ASSERT_EQ(n, 4000);
  const double mean = sum / n;
  EXPECT_NEAR(mean, -0.25, 0.02);
  EXPECT_NEAR(std::sqrt(sq / n - mean * mean), 0.4, 0.02);
}

TEST(TransitionSimulation, FingerInsideABlockIsRejectedAndBalanced) {
  const Episode e = descending_episode(1);
  // A block right where the simulated poses are: every finger placement hits it.
  const Pose p = e.observations[0].robot.pose;
  const PointCloud cloud = floor_with_block({p.x + 0.05, p.y, p.z + 0.02});
  augment::TransitionSimulationConfig config;
  config.sigma = 0.1;
  const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
  Rng rng(5);
  augment::SimulationCounts counts;
  const std::vector<augment::SampleSpec> specs = ts.simulate(e, 0, cloud, rng, &counts);
  ASSERT_EQ(specs.size(), 5u);
  for (std::size_t i = 1; i < specs.size(); ++i) {
    EXPECT_EQ(specs[i].origin, augment::SampleOrigin::kBalanced);
    EXPECT_EQ(specs[i].action, specs[0].action);
    EXPECT_EQ(specs[i].robot.pose.x, specs[0].robot.pose.x);
  }
  EXPECT_EQ(counts.rejected_collision, 4);
  // Without data balancing the invalid samples are dropped.
  config.data_balancing = false;
  augment::SimulationCounts dropped;
  EXPECT_EQ(
      augment::TransitionSimulator(config, ActionLimits{}, Workspace{}).simulate(e, 0, cloud, rng, &dropped).size(),
      1u);
  // Without the validity check they are kept, as in the reference.
  config.validity_check = false;
  augment::SimulationCounts kept;
  EXPECT_EQ(augment::TransitionSimulator(config, ActionLimits{}, Workspace{}).simulate(e, 0, cloud, rng, &kept).size(),
            5u);
  EXPECT_EQ(kept.simulated, 4);
}

TEST(TransitionSimulation, HoldingAndWorkspaceMakeSamplesInvalid) {
  const Episode holding = descending_episode(3, /*holding_from=*/0);
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  const augment::TransitionSimulator ts(augment::TransitionSimulationConfig{}, ActionLimits{}, Workspace{});
  Rng rng(6);
  augment::SimulationCounts counts;
  const auto specs = ts.simulate(holding, 1, floor, rng, &counts);
  ASSERT_EQ(specs.size(), 5u);
  EXPECT_EQ(counts.rejected_holding, 4);
  EXPECT_EQ(counts.balanced, 4);
  // p' on the workspace's y edge, the inverse move pointing outward: most noisy poses leave it.
  Episode edge = descending_episode(1);
  edge.observations[1].robot.pose.y = 0.2;
  augment::TransitionSimulationConfig wide;
  wide.breadth_n = 200;
  augment::SimulationCounts edge_counts;
  augment::TransitionSimulator(wide, ActionLimits{}, Workspace{}).simulate(edge, 0, floor, rng, &edge_counts);
  EXPECT_GT(edge_counts.rejected_workspace, 50);
  EXPECT_LT(edge_counts.rejected_workspace, 190);
  EXPECT_EQ(edge_counts.rejected_workspace + edge_counts.simulated, 200);
}

TEST(TransitionSimulation, CountsAreNTimesMPerEligibleStep) {
  const Episode e = descending_episode(6, /*holding_from=*/3);
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  augment::TransitionSimulationConfig config;
  config.breadth_n = 3;
  config.depth_m = 2;
  const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
  Rng rng(7);
  augment::SimulationCounts counts;
  std::size_t total = 0;
  for (std::size_t t = 0; t < e.num_steps(); ++t) total += ts.simulate(e, t, floor, rng, &counts).size();
  // Paper mode: every step gives n x m samples, simulated or balanced (holding steps).
  EXPECT_EQ(total, 6u * (1 + 3 * 2));
  EXPECT_EQ(counts.balanced, 3 * 3 * 2);
}

TEST(TransitionSimulation, ReferenceSwitchesReproduceTheReferenceCounts) {
  // The reference inserts T + n * K items, K = steps with t >= 2, s_{t-1} not holding and
  // not the last transition. Here T = 8 and holding starts at observation 5: t = 2..5 qualify
  // (s_{t-1} = s_1..s_4 not holding), t = 6 does not (s_5 holds), t = 7 is the last.
  const Episode e = descending_episode(8, /*holding_from=*/5);
  const PointCloud floor = floor_with_block({0.9, 0.9, 0.025});
  const augment::TransitionSimulator ts(augment::TransitionSimulationConfig::reference(), ActionLimits{}, Workspace{});
  Rng rng(8);
  augment::SimulationCounts counts;
  std::size_t total = 0;
  for (std::size_t t = 0; t < e.num_steps(); ++t) total += ts.simulate(e, t, floor, rng, &counts).size();
  EXPECT_EQ(total, 8u + 4u * 4u);
  EXPECT_EQ(counts.balanced, 0);
  EXPECT_EQ(counts.rejected, 0);
}

TEST(GripperCollision, CountsPointsInsideThePadsAndPalm) {
  PointCloud cloud;
  const Pose g{0.4, 0.1, 0.1, M_PI / 2};                                   // fingers separate along world y
  cloud.push_back(Eigen::Vector3f(0.4f, 0.15f, 0.11f), kSegmentObject0);   // inside the +x pad (world +y)
  cloud.push_back(Eigen::Vector3f(0.4f, 0.103f, 0.11f), kSegmentObject0);  // between the open fingers: free
  cloud.push_back(Eigen::Vector3f(0.45f, 0.10f, 0.17f), kSegmentObject0);  // beside the palm (1.5 cm half width): free
  cloud.push_back(Eigen::Vector3f(0.40f, 0.14f, 0.17f), kSegmentObject0);  // in the palm
  cloud.push_back(Eigen::Vector3f(0.4f, 0.15f, 0.09f), kSegmentObject0);   // below the tips: free
  EXPECT_EQ(augment::gripper_collisions(cloud, g, 1.0), 2);
  // Closed, the pads sit at the centre: the point between the open fingers is now in one.
  EXPECT_EQ(augment::gripper_collisions(cloud, g, 0.0), 2);
  PointCloud between;
  between.push_back(Eigen::Vector3f(0.4f, 0.103f, 0.11f), kSegmentObject0);
  EXPECT_EQ(augment::gripper_collisions(between, g, 1.0), 0);
  EXPECT_EQ(augment::gripper_collisions(between, g, 0.0), 1);
  const PointCloud near = augment::points_near(cloud, g.position(), 0.02, 0.12);
  EXPECT_EQ(near.size(), 1u);  // only the point between the fingers is within 2 cm and below 0.12
}

}  // namespace
}  // namespace seil
