#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "seil/core/error.h"
#include "seil/tasks/episode_workers.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/tasks/waypoint_expert.h"

namespace seil {
namespace {

TEST(Registry, KnowsTheTasksAndRejectsUnknownNames) {
  const auto names = tasks::task_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "block_stacking"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "block_in_bowl"), names.end());
  try {
    tasks::make_task("block_juggling");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("block_juggling"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("block_stacking"), std::string::npos);
  }
}

TEST(EpisodeWorkers, EveryIndexRunsOnceOnItsWorkersEnvironment) {
  tasks::Environment env(tasks::make_task("block_stacking"));
  const tasks::EnvironmentPool pool(env, 3);
  ASSERT_EQ(pool.envs().size(), 3u);
  EXPECT_EQ(pool.envs()[0], &env);
  EXPECT_EQ(pool.envs()[1]->task().name(), "block_stacking");
  std::vector<std::atomic<int>> runs(11);
  std::vector<const tasks::Environment*> ran_on(11);
  std::atomic<int> inits{0};
  std::vector<std::thread::id> threads(11);
  tasks::for_each_episode(
      pool.envs(), 11,
      [&](tasks::Environment& e, int i) {
        ++runs[i];
        ran_on[i] = &e;
        threads[i] = std::this_thread::get_id();
      },
      [&] { ++inits; });
  EXPECT_EQ(inits, 3);
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(runs[i], 1) << i;
    EXPECT_NE(threads[i], std::this_thread::get_id()) << "several workers: none runs in the caller's thread";
    EXPECT_NE(std::find(pool.envs().begin(), pool.envs().end(), ran_on[i]), pool.envs().end());
  }
  // One environment: the calling thread, no worker_init.
  inits = 0;
  const std::thread::id caller = std::this_thread::get_id();
  int ran = 0;
  tasks::for_each_episode(
      {&env}, 2,
      [&](tasks::Environment&, int) {
        EXPECT_EQ(std::this_thread::get_id(), caller);
        ++ran;
      },
      [&] { ++inits; });
  EXPECT_EQ(ran, 2);
  EXPECT_EQ(inits, 0);
}

TEST(EpisodeWorkers, TheFirstErrorStopsTheWorkAndReachesTheCaller) {
  tasks::Environment env(tasks::make_task("block_stacking"));
  const tasks::EnvironmentPool pool(env, 2);
  std::atomic<int> started{0};
  try {
    for_each_episode(pool.envs(), 1000, [&](tasks::Environment&, int i) {
      ++started;
      if (i == 3) throw Error("episode 3 failed");
      // Episodes take milliseconds; empty ones let the other worker run all 1000 while the
      // process's first throw unwinds (seen on a fast processor: started == 1000).
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "episode 3 failed");
  }
  EXPECT_LT(started, 1000) << "work went on after the error";
  EXPECT_EQ(tasks::worker_count(0, 1), 1);
  EXPECT_EQ(tasks::worker_count(5, 3), 3);
  EXPECT_EQ(tasks::worker_count(2, 50), 2);
}

TEST(Rollout, EpisodeHasOneMoreObservationThanActions) {
  tasks::Environment env(tasks::make_task("block_stacking"));
  const Episode e = tasks::expert_episode(env, 3);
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
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  tasks::RolloutOptions options;
  options.capture = false;
  const Episode e = tasks::rollout(
      env, 5,
      [](const Observation&) {
        return Action{1.0, 0, 0, 0, 0};
      },
      options);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.num_steps(), 100u);
  EXPECT_TRUE(e.observations.back().frames.empty());
  // Another limit for a measurement, and 0 for the task's own again.
  env.set_max_steps(7);
  EXPECT_EQ(tasks::rollout(
                env, 5,
                [](const Observation&) {
                  return Action{1.0, 0, 0, 0, 0};
                },
                options)
                .num_steps(),
            7u);
  env.set_max_steps(0);
  EXPECT_EQ(env.max_steps(), 100);
  EXPECT_THROW(env.set_max_steps(-1), Error);
}

TEST(WaypointExpert, SymmetricYawIsNearestToReference) {
  EXPECT_NEAR(tasks::nearest_symmetric_yaw(1.4, 0.0, M_PI / 2), 1.4 - M_PI / 2, 1e-12);
  EXPECT_NEAR(tasks::nearest_symmetric_yaw(0.3, 0.0, M_PI / 2), 0.3, 1e-12);
  EXPECT_NEAR(tasks::nearest_symmetric_yaw(-1.0, 0.0, M_PI / 2), -1.0 + M_PI / 2, 1e-12);
}

}  // namespace
}  // namespace seil
