#pragma once
// Spreading independent episodes over worker threads, one environment each, so that all
// cores are busy during evaluation and collection. Each index runs exactly once, on
// whichever worker is free; callers make results depend on the index alone (per-episode
// seeds), so they do not depend on the number of workers or on scheduling.
#include <functional>
#include <memory>
#include <vector>

#include "seil/tasks/environment.h"

namespace seil::tasks {

// Runs body(env, index) for index = 0 .. count-1, worker w using envs[w]. With one
// environment everything runs in the calling thread (and worker_init is not called);
// otherwise worker_init (if set) runs first in each worker thread (e.g. to set that thread's tensor-library thread
// count). The first exception thrown by a body stops the hand-out of new indices and is rethrown here after every
// worker has finished its current index.
void for_each_episode(const std::vector<Environment*>& envs, int count,
                      const std::function<void(Environment& env, int index)>& body,
                      const std::function<void()>& worker_init = {});

// `count` environments of the same task and simulation settings as `env` (the first is
// `env` itself): the workers of for_each_episode.
class EnvironmentPool {
 public:
  EnvironmentPool(Environment& env, int count);
  const std::vector<Environment*>& envs() const { return envs_; }

 private:
  std::vector<std::unique_ptr<Environment>> owned_;
  std::vector<Environment*> envs_;
};

// Worker threads to use when the user asked for `requested` (0: one per hardware thread),
// never more than `episodes`.
int worker_count(int requested, int episodes);

}  // namespace seil::tasks
