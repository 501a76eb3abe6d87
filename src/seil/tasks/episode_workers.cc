#include "seil/tasks/episode_workers.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "seil/tasks/registry.h"

namespace seil::tasks {

void for_each_episode(const std::vector<Environment*>& envs, int count,
                      const std::function<void(Environment& env, int index)>& body,
                      const std::function<void()>& worker_init) {
  if (envs.empty()) throw std::invalid_argument("for_each_episode: no environments");
  if (envs.size() == 1) {
    for (int i = 0; i < count; ++i) body(*envs[0], i);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&](Environment* env) {
    try {
      if (worker_init) worker_init();
      for (int i = next++; i < count && !failed; i = next++) body(*env, i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!first_error) first_error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  // Every worker gets a thread of its own, so worker_init never changes the caller's thread.
  for (Environment* env : envs) threads.emplace_back(work, env);
  for (std::thread& t : threads) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

EnvironmentPool::EnvironmentPool(Environment& env, int count) {
  envs_.push_back(&env);
  for (int i = 1; i < count; ++i) {
    owned_.push_back(std::make_unique<Environment>(make_task(env.task().name()), env.sim().config()));
    owned_.back()->set_max_steps(env.max_steps());
    envs_.push_back(owned_.back().get());
  }
}

int worker_count(int requested, int episodes) {
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int wanted = requested > 0 ? requested : hardware;
  return std::max(1, std::min(wanted, episodes));
}

}  // namespace seil::tasks
