#include <gtest/gtest.h>

#include "seil/tasks/drawer_opening/drawer_opening.h"
#include "task_checks.h"

namespace seil {
namespace {

TEST(DrawerOpening, ExpertSucceedsInAtLeast95Of100Seeds) {
  EXPECT_GE(testing::expert_successes("drawer_opening", 100, 5000), 95);
}

TEST(DrawerOpening, RandomActionsSucceedInAtMost2Of100Seeds) {
  EXPECT_LE(testing::random_successes("drawer_opening", 100, 6000), 2);
}

class DrawerOpeningStates : public ::testing::Test {
 protected:
  tasks::Environment env{tasks::make_task("drawer_opening")};
  void SetUp() override { env.reset(1); }
  bool opened_by(double q) {
    env.mutable_sim().set_joint_position(tasks::cabinet_slide_joint("cabinet"), q);
    env.mutable_sim().advance(300);
    return env.task().success(env.sim());
  }
};

TEST_F(DrawerOpeningStates, ClosedDrawerStaysClosed) {
  env.mutable_sim().advance(1000);
  EXPECT_NEAR(tasks::DrawerOpeningTask::opening(env.sim()), 0.0, 1e-4);
  EXPECT_FALSE(env.task().success(env.sim()));
}

TEST_F(DrawerOpeningStates, DrawerOpenedByTenCentimetresFails) {
  EXPECT_FALSE(opened_by(0.10));
  // Left alone, the drawer stays where it was put.
  EXPECT_NEAR(tasks::DrawerOpeningTask::opening(env.sim()), 0.10, 1e-4);
}

TEST_F(DrawerOpeningStates, DrawerOpenedBy18CentimetresSucceeds) { EXPECT_TRUE(opened_by(0.18)); }

TEST(DrawerOpening, HandleTargetsStayInsideTheWorkspace) {
  // The reference's placement puts the grasp point and the end of the pull within the
  // workspace (to within 2 mm of its edge at the extreme corners of the draw).
  tasks::Environment env(tasks::make_task("drawer_opening"));
  const Workspace& ws = env.sim().config().workspace;
  const tasks::CabinetGeometry& c = tasks::DrawerOpeningTask::cabinet();
  for (int k = 0; k < 200; ++k) {
    env.reset(derive_seed(11, k));
    const Eigen::Isometry3d X_WC = Eigen::Translation3d(env.sim().object_position(0)) * env.sim().object_orientation(0);
    const double x = c.handle_x() - tasks::DrawerOpeningTask::kGraspBehindBar_m;
    for (double along : {x, x + tasks::DrawerOpeningTask::kPullDistance_m}) {
      const Eigen::Vector3d p = X_WC * Eigen::Vector3d(along, 0, 0.05);
      EXPECT_LE((p - ws.clip(p)).norm(), 0.002) << "seed index " << k;
    }
  }
}

TEST(DrawerOpening, SameSeedSameEpisode) {
  tasks::Environment a(tasks::make_task("drawer_opening")), b(tasks::make_task("drawer_opening"));
  testing::expect_same_episode(tasks::expert_episode(a, 7), tasks::expert_episode(b, 7));
}

TEST(DrawerOpening, FusedCloudShowsTheCabinet) {
  tasks::Environment env(tasks::make_task("drawer_opening"));
  for (int k = 0; k < 5; ++k) {
    env.reset(derive_seed(21, k));
    const PointCloud cloud = fuse_frames(env.sim().capture());
    int cabinet = 0;
    for (SegmentLabel s : cloud.segments) cabinet += s == kSegmentObject0;
    EXPECT_GT(cabinet, 1000) << "seed index " << k;
  }
}

}  // namespace
}  // namespace seil
