#include <gtest/gtest.h>

#include "seil/sim/simulation.h"
#include "test_scenes.h"

namespace seil {
namespace {

using testing::cube_scene;
using testing::move_to;

TEST(Gripper, StartsAtStartPoseOpen) {
  sim::Simulation sim = cube_scene();
  const RobotState r = sim.robot_state();
  EXPECT_NEAR(r.pose.x, 0.45, 1e-6);
  EXPECT_NEAR(r.pose.y, 0.0, 1e-6);
  EXPECT_NEAR(r.pose.z, 0.2, 1e-6);
  EXPECT_NEAR(r.opening, 1.0, 1e-6);
  EXPECT_FALSE(r.holding);
}

TEST(Gripper, StepsAreClippedTo2cmAndPiOver8) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.6, 0.15, 0.025}, 0.0);
  const sim::StepInfo info = sim.step(Action{1.0, 0.05, 0.0, -0.10, 1.0});
  EXPECT_FALSE(info.clipped);
  const Pose p = sim.robot_state().pose;
  EXPECT_NEAR(p.x, 0.47, 1.5e-3);
  EXPECT_NEAR(p.z, 0.18, 1.5e-3);
  EXPECT_NEAR(p.yaw, M_PI / 8, 0.012);
}

TEST(Gripper, WorkspaceClipIsReportedAndEnforced) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.3, -0.15, 0.025}, 0.0);
  sim::StepInfo info;
  for (int i = 0; i < 5; ++i) info = sim.step(Action{1.0, 0.0, 0.0, 0.02, 0.0});
  EXPECT_TRUE(info.clipped);
  EXPECT_NEAR(sim.robot_state().pose.z, 0.25, 1.5e-3);
}

TEST(Gripper, GraspHoldsCubeThroughFrictionWhileLifting) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.45, 0.0, 0.025}, 0.2);
  sim.advance(100);
  move_to(sim, Pose{0.45, 0.0, 0.025, 0.2}, 1.0);
  EXPECT_FALSE(sim.robot_state().holding);
  sim.step(Action{0.0, 0, 0, 0, 0});  // close
  EXPECT_TRUE(sim.robot_state().holding);
  EXPECT_EQ(sim.held_object(), 0);
  EXPECT_NEAR(sim.robot_state().opening, 0.025 / 0.045, 0.05);  // the cube keeps the fingers apart
  move_to(sim, Pose{0.45, 0.0, 0.15, 0.2}, 0.0);
  EXPECT_TRUE(sim.robot_state().holding);
  EXPECT_GT(sim.object_position(0).z(), 0.14);
  EXPECT_FALSE(sim.object_touches_table(0));
  sim.step(Action{1.0, 0, 0, 0, 0});  // open: the cube falls
  sim.advance(300);
  EXPECT_FALSE(sim.robot_state().holding);
  EXPECT_NEAR(sim.object_position(0).z(), 0.025, 2e-3);
  EXPECT_TRUE(sim.object_touches_table(0));
}

TEST(Gripper, ClosingOnNothingIsNotHolding) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.3, 0.15, 0.025}, 0.0);
  sim.step(Action{0.0, 0, 0, -0.02, 0});
  EXPECT_FALSE(sim.robot_state().holding);
  EXPECT_LT(sim.robot_state().opening, 0.05);
}

TEST(Simulation, SameActionsGiveIdenticalStates) {
  auto run = [] {
    sim::Simulation sim = cube_scene();
    sim.place_object(0, {0.45, 0.0, 0.025}, 0.3);
    move_to(sim, Pose{0.45, 0.0, 0.025, 0.3}, 1.0);
    sim.step(Action{0.0, 0, 0, 0, 0});
    sim.step(Action{0.0, 0.01, 0.0, 0.02, 0.1});
    return sim.state();
  };
  EXPECT_EQ(run(), run());
}

TEST(Simulation, StateRoundTripRestoresTheScene) {
  sim::Simulation sim = cube_scene();
  sim.place_object(0, {0.45, 0.0, 0.025}, 0.3);
  sim.step(Action{1.0, 0.01, 0.0, -0.02, 0.0});
  const std::vector<double> saved = sim.state();
  const Pose before = sim.robot_state().pose;
  sim.step(Action{0.0, 0.02, 0.02, -0.02, 0.3});
  sim.set_state(saved);
  EXPECT_EQ(sim.state(), saved);
  EXPECT_NEAR(sim.robot_state().pose.x, before.x, 1e-12);
  EXPECT_THROW(sim.set_state(std::vector<double>(3, 0.0)), std::runtime_error);
}

}  // namespace
}  // namespace seil
