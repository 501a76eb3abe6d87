#include <gtest/gtest.h>

#include "seil/core/error.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil {
namespace {

TEST(Registry, KnowsTheTasksAndRejectsUnknownNames) {
  const auto names = task_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "block_stacking"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "block_in_bowl"), names.end());
  try {
    make_task("block_juggling");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("block_juggling"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("block_stacking"), std::string::npos);
  }
}

TEST(Rollout, EpisodeHasOneMoreObservationThanActions) {
  Environment env(make_task("block_stacking"));
  const Episode e = expert_episode(env, 3);
  EXPECT_TRUE(e.success);
  EXPECT_EQ(e.observations.size(), e.num_steps() + 1);
  EXPECT_EQ(e.seed, 3u);
  EXPECT_EQ(e.observations.front().frames.size(), 2u);
  // The expert's labels stay within the per-step limits.
  for (const Action& a : e.actions) {
    EXPECT_LE(std::abs(a.dx), 0.02 + 1e-12);
    EXPECT_LE(std::abs(a.dyaw), M_PI / 8 + 1e-12);
    EXPECT_TRUE(a.p_open == 0.0 || a.p_open == 1.0);
  }
  // Observations follow the actions: s_{t+1} is about s_t moved by a_t.
  for (std::size_t t = 0; t + 1 < e.observations.size(); ++t) {
    const Pose& p = e.observations[t].robot.pose;
    const Pose& q = e.observations[t + 1].robot.pose;
    EXPECT_NEAR(q.x - p.x, e.actions[t].dx, 2e-3);
    EXPECT_NEAR(q.z - p.z, e.actions[t].dz, 2e-3);
  }
}

TEST(Rollout, EpisodesEndAtTheStepLimit) {
  Environment env(make_task("block_in_bowl"));
  RolloutOptions options;
  options.capture = false;
  const Episode e = rollout(env, 5, [](const Observation&) { return Action{1.0, 0, 0, 0, 0}; }, options);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.num_steps(), 100u);
  EXPECT_TRUE(e.observations.back().frames.empty());
}

TEST(WaypointExpert, SymmetricYawIsNearestToReference) {
  EXPECT_NEAR(nearest_symmetric_yaw(1.4, 0.0, M_PI / 2), 1.4 - M_PI / 2, 1e-12);
  EXPECT_NEAR(nearest_symmetric_yaw(0.3, 0.0, M_PI / 2), 0.3, 1e-12);
  EXPECT_NEAR(nearest_symmetric_yaw(-1.0, 0.0, M_PI / 2), -1.0 + M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace seil
