#include "seil/eval/evaluator.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <stdexcept>

#include "seil/core/rng.h"
#include "seil/tasks/episode_workers.h"

namespace seil::eval {

std::vector<std::uint64_t> evaluation_seeds(const EvalOptions& options) {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t k = 0; static_cast<int>(seeds.size()) < options.episodes; ++k) {
    const std::uint64_t s = derive_seed(options.seed, k);
    if (options.excluded_seeds.count(s) == 0) seeds.push_back(s);
  }
  return seeds;
}

EvalResult evaluate(const std::vector<tasks::Environment*>& envs, const tasks::PolicyFn& policy,
                    const EvalOptions& options) {
  if (options.on_step && envs.size() > 1) {
    throw std::invalid_argument("evaluate: a step observer needs a single worker");
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::uint64_t> seeds = evaluation_seeds(options);
  const int n = static_cast<int>(seeds.size());
  EvalResult result;
  result.seeds = seeds;
  result.success.assign(n, false);
  result.steps.assign(n, 0);
  tasks::RolloutOptions rollout_options;
  rollout_options.record_observations = false;
  rollout_options.on_step = options.on_step;
  std::mutex report_mutex;
  const int threads_each = std::max(1, torch::get_num_threads() / static_cast<int>(envs.size()));
  for_each_episode(
      envs, n,
      [&](tasks::Environment& env, int index) {
        if (options.on_episode_start) options.on_episode_start(seeds[index]);
        const Episode e = tasks::rollout(env, seeds[index], policy, rollout_options);
        std::lock_guard<std::mutex> lock(report_mutex);
        result.success[index] = e.success;
        result.steps[index] = static_cast<int>(e.num_steps());
        if (options.on_episode) options.on_episode(index, e);
      },
      [threads_each] { torch::set_num_threads(threads_each); });
  long total_steps = 0;
  for (int i = 0; i < n; ++i) {
    result.successes += result.success[i];
    total_steps += result.steps[i];
  }
  result.episodes = n;
  result.success_rate = n ? static_cast<double>(result.successes) / n : 0.0;
  result.mean_steps = n ? static_cast<double>(total_steps) / n : 0.0;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

EvalResult evaluate(tasks::Environment& env, const tasks::PolicyFn& policy, const EvalOptions& options) {
  return evaluate(std::vector<tasks::Environment*>{&env}, policy, options);
}

}  // namespace seil::eval
