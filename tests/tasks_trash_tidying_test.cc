#include <gtest/gtest.h>

#include "seil/tasks/trash_tidying/trash_tidying.h"
#include "task_checks.h"

namespace seil {
namespace {

TEST(TrashTidying, ExpertSucceedsInAtLeast95Of100Seeds) {
  EXPECT_GE(testing::expert_successes("trash_tidying", 100, 9000), 95);
}

TEST(TrashTidying, RandomActionsSucceedInAtMost2Of100Seeds) {
  EXPECT_LE(testing::random_successes("trash_tidying", 100, 9500), 2);
}

class TrashTidyingStates : public ::testing::Test {
 protected:
  tasks::Environment env{tasks::make_task("trash_tidying")};
  const double bin_yaw = 0.3;
  void SetUp() override {
    env.reset(1);
    sim::Simulation& sim = env.mutable_sim();
    // The pieces to one side, then the bin where the tests want it.
    for (int k = 1; k <= 3; ++k) sim.place_object(k, {0.3 + 0.1 * k, -0.17, rest_z(k)}, 0.0);
    sim.place_fixture(tasks::TrashTidyingTask::kBin, {0.5, 0.05, 0.0}, bin_yaw);
  }
  double rest_z(int k) const { return tasks::TrashTidyingTask::rest_height(env.sim(), k); }
  // Piece k dropped from above its spot in the bin.
  void drop_in_bin(int k) {
    env.mutable_sim().place_object(k, tasks::TrashTidyingTask::drop_spot(env.sim(), k), bin_yaw);
  }
  bool settled_success() {
    env.mutable_sim().advance(400);
    return env.task().success(env.sim());
  }
};

TEST_F(TrashTidyingStates, AllPiecesInTheBinSucceed) {
  for (int k = 1; k <= 3; ++k) drop_in_bin(k);
  EXPECT_TRUE(settled_success());
  // They rest on the bin's floor.
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(tasks::TrashTidyingTask::in_bin_frame(env.sim(), k).z(),
                tasks::TrashTidyingTask::bin().floor_thickness_m + rest_z(k), 3e-3)
        << k;
  }
}

TEST_F(TrashTidyingStates, TwoPiecesInTheBinFail) {
  drop_in_bin(1);
  drop_in_bin(3);
  EXPECT_FALSE(settled_success());
}

TEST_F(TrashTidyingStates, PieceOnTheRimFails) {
  for (int k = 1; k <= 2; ++k) drop_in_bin(k);
  // The carton lying across the rim's wall, outside the inner walls.
  const double side = tasks::TrashTidyingTask::bin().outer_half_side_m() + 0.02;
  const Eigen::Vector3d at = env.sim().object_position(tasks::TrashTidyingTask::kBin) +
                             env.sim().object_orientation(tasks::TrashTidyingTask::kBin) * Eigen::Vector3d(side, 0, 0);
  env.mutable_sim().place_object(3, at + Eigen::Vector3d(0, 0, rest_z(3)), bin_yaw);
  EXPECT_FALSE(settled_success());
}

TEST_F(TrashTidyingStates, ClosedGripperFails) {
  for (int k = 1; k <= 3; ++k) drop_in_bin(k);
  env.mutable_sim().step(Action{0.0, 0, 0, 0.02, 0});
  EXPECT_FALSE(settled_success());
}

TEST(TrashTidying, SameSeedSameEpisode) {
  tasks::Environment a(tasks::make_task("trash_tidying")), b(tasks::make_task("trash_tidying"));
  testing::expect_same_episode(tasks::expert_episode(a, 7), tasks::expert_episode(b, 7));
}

TEST(TrashTidying, FusedCloudShowsTheBinAndEveryPiece) {
  tasks::Environment env(tasks::make_task("trash_tidying"));
  for (int k = 0; k < 5; ++k) {
    env.reset(derive_seed(21, k));
    const PointCloud cloud = fuse_frames(env.sim().capture());
    int count[4] = {0, 0, 0, 0};
    for (SegmentLabel s : cloud.segments) {
      if (s >= kSegmentObject0 && s < kSegmentObject0 + 4) ++count[s - kSegmentObject0];
    }
    EXPECT_GT(count[0], 1000) << "bin, seed index " << k;
    // The ball is a mesh: the cameras see its hull.
    for (int piece = 1; piece <= 3; ++piece) EXPECT_GT(count[piece], 100) << "piece " << piece << ", seed index " << k;
  }
}

TEST(TrashTidying, InitialPiecesRestApartOnTheTable) {
  tasks::Environment env(tasks::make_task("trash_tidying"));
  for (int k = 0; k < 100; ++k) {
    env.reset(derive_seed(31, k));
    const sim::Simulation& sim = env.sim();
    for (int i = 0; i <= 3; ++i) {
      for (int j = i + 1; j <= 3; ++j) EXPECT_FALSE(sim.objects_touch(i, j)) << k << ": " << i << ", " << j;
    }
    for (int piece = 1; piece <= 3; ++piece) {
      EXPECT_TRUE(sim.object_touches_table(piece)) << k << ": " << piece;
      EXPECT_NEAR(sim.object_position(piece).z(), tasks::TrashTidyingTask::rest_height(sim, piece), 2e-3) << k;
    }
  }
}

}  // namespace
}  // namespace seil
