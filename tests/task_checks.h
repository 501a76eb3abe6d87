#pragma once
// Checks every task must pass: its expert succeeds from almost every seed, random actions
// almost never do, and a seed fixes the whole episode.
#include <gtest/gtest.h>

#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"

namespace seil::testing {

inline int expert_successes(const std::string& task, int episodes, std::uint64_t seed) {
  tasks::Environment env(tasks::make_task(task));
  tasks::RolloutOptions options;
  options.record_observations = false;
  int successes = 0;
  for (int k = 0; k < episodes; ++k) successes += tasks::expert_episode(env, derive_seed(seed, k), options).success;
  return successes;
}

inline int random_successes(const std::string& task, int episodes, std::uint64_t seed) {
  tasks::Environment env(tasks::make_task(task));
  tasks::RolloutOptions options;
  options.record_observations = false;
  options.capture = false;
  int successes = 0;
  for (int k = 0; k < episodes; ++k) {
    successes += tasks::rollout(env, derive_seed(seed, k),
                                tasks::random_policy(derive_seed(seed + 1, k), ActionLimits{}), options)
                     .success;
  }
  return successes;
}

inline void expect_same_episode(const Episode& a, const Episode& b) {
  ASSERT_EQ(a.num_steps(), b.num_steps());
  ASSERT_EQ(a.observations.size(), b.observations.size());
  EXPECT_EQ(a.success, b.success);
  for (std::size_t t = 0; t < a.num_steps(); ++t) {
    EXPECT_EQ(a.actions[t].dx, b.actions[t].dx);
    EXPECT_EQ(a.actions[t].p_open, b.actions[t].p_open);
  }
  for (std::size_t t = 0; t < a.observations.size(); ++t) {
    EXPECT_EQ(a.observations[t].sim_state, b.observations[t].sim_state);
    ASSERT_EQ(a.observations[t].frames.size(), b.observations[t].frames.size());
    for (std::size_t c = 0; c < a.observations[t].frames.size(); ++c) {
      EXPECT_EQ(a.observations[t].frames[c].depth_m, b.observations[t].frames[c].depth_m);
      EXPECT_EQ(a.observations[t].frames[c].segments, b.observations[t].frames[c].segments);
    }
  }
}

}  // namespace seil::testing
