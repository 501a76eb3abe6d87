#include <gtest/gtest.h>

#include "seil/tasks/block_in_bowl/block_in_bowl.h"
#include "task_checks.h"

namespace seil {
namespace {

TEST(BlockInBowl, ExpertSucceedsInAtLeast98Of100Seeds) {
  EXPECT_GE(testing::expert_successes("block_in_bowl", 100, 3000), 98);
}

TEST(BlockInBowl, RandomActionsSucceedInAtMost2Of100Seeds) {
  EXPECT_LE(testing::random_successes("block_in_bowl", 100, 4000), 2);
}

class BlockInBowlStates : public ::testing::Test {
 protected:
  tasks::Environment env{tasks::make_task("block_in_bowl")};
  const Eigen::Vector3d bowl{0.45, -0.08, 0.0};
  void SetUp() override {
    env.reset(1);
    for (int i = 0; i < 4; ++i) env.mutable_sim().step(Action{1.0, 0.02, 0.02, 0.02, 0});
    env.mutable_sim().place_object(1, bowl, 0.3);
  }
  bool cube_at(const Eigen::Vector3d& p, int settle_steps = 300) {
    env.mutable_sim().place_object(0, p, 0.2);
    env.mutable_sim().advance(settle_steps);
    return env.task().success(env.sim());
  }
};

TEST_F(BlockInBowlStates, CubeRestingInTheBowlSucceeds) {
  EXPECT_TRUE(cube_at(bowl + Eigen::Vector3d(0, 0, 0.006 + 0.025 + 0.002)));
  // It really rests on the bowl's base, not sunk into it.
  EXPECT_NEAR(env.sim().object_position(0).z(), 0.031, 2e-3);
}

TEST_F(BlockInBowlStates, CubeBesideTheBowlFails) { EXPECT_FALSE(cube_at(bowl + Eigen::Vector3d(0.13, 0, 0.025))); }

TEST_F(BlockInBowlStates, CubeLeaningOnTheOutsideWallFails) {
  // Touching the bowl from outside: in contact, but too far from its centre.
  EXPECT_FALSE(cube_at(bowl + Eigen::Vector3d(0.0, 0.1, 0.025)));
}

TEST_F(BlockInBowlStates, TippedBowlFails) {
  sim::Simulation& sim = env.mutable_sim();
  sim.set_object_pose(1, bowl + Eigen::Vector3d(0, 0, 0.08),
                      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
  sim.place_object(0, bowl + Eigen::Vector3d(0, 0, 0.03), 0.0);
  sim.advance(1);
  EXPECT_FALSE(env.task().success(sim));
}

TEST(BlockInBowl, SameSeedSameEpisode) {
  tasks::Environment a(tasks::make_task("block_in_bowl")), b(tasks::make_task("block_in_bowl"));
  testing::expect_same_episode(tasks::expert_episode(a, 7), tasks::expert_episode(b, 7));
}

}  // namespace
}  // namespace seil
