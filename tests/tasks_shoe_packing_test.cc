#include <gtest/gtest.h>

#include "seil/tasks/shoe_packing/shoe_packing.h"
#include "task_checks.h"

namespace seil {
namespace {

TEST(ShoePacking, ExpertSucceedsInAtLeast95Of100Seeds) {
  EXPECT_GE(testing::expert_successes("shoe_packing", 100, 7000), 95);
}

TEST(ShoePacking, RandomActionsSucceedInAtMost2Of100Seeds) {
  EXPECT_LE(testing::random_successes("shoe_packing", 100, 8000), 2);
}

class ShoePackingStates : public ::testing::Test {
 protected:
  tasks::Environment env{tasks::make_task("shoe_packing")};
  const double rack_yaw = 0.4;
  void SetUp() override {
    env.reset(1);
    sim::Simulation& sim = env.mutable_sim();
    // Shoes out of the way, gripper up, then the rack where the tests want it.
    sim.place_object(1, {0.3, -0.17, 0.0}, 0.0);
    sim.place_object(2, {0.3, 0.17, 0.0}, 0.0);
    sim.place_fixture(0, {0.5, 0.0, 0.0}, rack_yaw);
  }
  Eigen::Quaterniond placed_heading() const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(rack_yaw - M_PI / 2, Eigen::Vector3d::UnitZ()));
  }
  void shoe_in_slot(int shoe, int k) {
    const Eigen::Vector3d at = tasks::ShoePackingTask::slot(env.sim(), k) + Eigen::Vector3d(0, 0, 0.002);
    env.mutable_sim().set_object_pose(shoe, at, placed_heading());
  }
  bool settled_success() {
    env.mutable_sim().advance(300);
    return env.task().success(env.sim());
  }
};

TEST_F(ShoePackingStates, BothShoesUprightInTheSlotsSucceed) {
  shoe_in_slot(1, 0);
  shoe_in_slot(2, 1);
  EXPECT_TRUE(settled_success());
  // They rest on the rack's top.
  EXPECT_NEAR(env.sim().object_position(1).z(), tasks::ShoePackingTask::rack().height_m, 2e-3);
}

TEST_F(ShoePackingStates, SwappedShoesSucceed) {
  shoe_in_slot(1, 1);
  shoe_in_slot(2, 0);
  EXPECT_TRUE(settled_success());
}

TEST_F(ShoePackingStates, ShoeOnItsSideInASlotFails) {
  shoe_in_slot(2, 1);
  // Lying on its side: rolled a quarter turn about its length.
  const Eigen::Vector3d at = tasks::ShoePackingTask::slot(env.sim(), 0) + Eigen::Vector3d(0, 0, 0.021);
  const Eigen::Quaterniond side = placed_heading() * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  env.mutable_sim().set_object_pose(1, at, side);
  EXPECT_FALSE(settled_success());
  EXPECT_TRUE(env.sim().objects_touch(1, 0));  // it fails for lying, not for missing the rack
}

TEST_F(ShoePackingStates, OneShoeInASlotAndOneOnTheTableFails) {
  shoe_in_slot(1, 0);
  EXPECT_FALSE(settled_success());
}

TEST_F(ShoePackingStates, BothShoesOnTheTableFail) { EXPECT_FALSE(settled_success()); }

TEST(ShoePacking, SameSeedSameEpisode) {
  tasks::Environment a(tasks::make_task("shoe_packing")), b(tasks::make_task("shoe_packing"));
  testing::expect_same_episode(tasks::expert_episode(a, 7), tasks::expert_episode(b, 7));
}

TEST(ShoePacking, FusedCloudShowsTheRackAndBothShoes) {
  tasks::Environment env(tasks::make_task("shoe_packing"));
  for (int k = 0; k < 5; ++k) {
    env.reset(derive_seed(21, k));
    const PointCloud cloud = fuse_frames(env.sim().capture());
    int count[3] = {0, 0, 0};
    for (SegmentLabel s : cloud.segments) {
      if (s >= kSegmentObject0 && s < kSegmentObject0 + 3) ++count[s - kSegmentObject0];
    }
    EXPECT_GT(count[0], 1000) << "rack, seed index " << k;
    EXPECT_GT(count[1], 200) << "shoe a, seed index " << k;
    EXPECT_GT(count[2], 200) << "shoe b, seed index " << k;
  }
}

TEST(ShoePacking, InitialObjectsDoNotOverlap) {
  tasks::Environment env(tasks::make_task("shoe_packing"));
  for (int k = 0; k < 100; ++k) {
    env.reset(derive_seed(31, k));
    const sim::Simulation& sim = env.sim();
    EXPECT_FALSE(sim.objects_touch(0, 1) || sim.objects_touch(0, 2) || sim.objects_touch(1, 2)) << k;
    for (int shoe = 1; shoe <= 2; ++shoe) EXPECT_NEAR(sim.object_position(shoe).z(), 0.0, 1e-3) << k;
  }
}

}  // namespace
}  // namespace seil
