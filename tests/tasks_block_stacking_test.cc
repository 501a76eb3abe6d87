#include <gtest/gtest.h>

#include "seil/tasks/block_stacking/block_stacking.h"
#include "task_checks.h"

namespace seil {
namespace {

TEST(BlockStacking, ExpertSucceedsInAtLeast98Of100Seeds) {
  EXPECT_GE(testing::expert_successes("block_stacking", 100, 1000), 98);
}

TEST(BlockStacking, RandomActionsSucceedInAtMost2Of100Seeds) {
  EXPECT_LE(testing::random_successes("block_stacking", 100, 2000), 2);
}

class BlockStackingStates : public ::testing::Test {
 protected:
  tasks::Environment env{tasks::make_task("block_stacking")};
  void SetUp() override {
    env.reset(1);
    // Gripper out of the way, open.
    for (int i = 0; i < 4; ++i) env.mutable_sim().step(Action{1.0, 0.02, 0.02, 0.02, 0});
  }
  bool stack(const Eigen::Vector3d& upper, int settle_steps) {
    sim::Simulation& sim = env.mutable_sim();
    sim.place_object(1, {0.40, -0.05, 0.025}, 0.0);
    sim.place_object(0, upper, 0.0);
    sim.advance(settle_steps);
    return env.task().success(sim);
  }
};

TEST_F(BlockStackingStates, CorrectStackSucceeds) { EXPECT_TRUE(stack({0.40, -0.05, 0.0751}, 200)); }

TEST_F(BlockStackingStates, StackOffCentreBy4cmFails) {
  EXPECT_FALSE(stack({0.44, -0.05, 0.0749}, 0));    // touching, but 4 cm off in x
  EXPECT_FALSE(stack({0.40, -0.01, 0.0749}, 0));    // 4 cm off in y
  EXPECT_FALSE(stack({0.44, -0.05, 0.0751}, 300));  // and once it has slid off
}

TEST_F(BlockStackingStates, CubesSideBySideFail) { EXPECT_FALSE(stack({0.46, -0.05, 0.025}, 100)); }

TEST(BlockStacking, SameSeedSameEpisodeDifferentSeedDifferentStart) {
  tasks::Environment a(tasks::make_task("block_stacking")), b(tasks::make_task("block_stacking"));
  testing::expect_same_episode(tasks::expert_episode(a, 42), tasks::expert_episode(b, 42));
  a.reset(42);
  const Eigen::Vector3d p42 = a.sim().object_position(0);
  a.reset(43);
  EXPECT_GT((a.sim().object_position(0) - p42).norm(), 1e-3);
}

}  // namespace
}  // namespace seil
