#include "seil/train/evaluator.h"

#include <chrono>

#include "seil/core/rng.h"

namespace seil {

std::vector<std::uint64_t> evaluation_seeds(const EvalOptions& options) {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t k = 0; static_cast<int>(seeds.size()) < options.episodes; ++k) {
    const std::uint64_t s = derive_seed(options.seed, k);
    if (options.excluded_seeds.count(s) == 0) seeds.push_back(s);
  }
  return seeds;
}

EvalResult evaluate(Environment& env, const PolicyFn& policy, const EvalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  EvalResult result;
  RolloutOptions rollout_options;
  rollout_options.record_observations = false;
  rollout_options.on_step = options.on_step;
  long total_steps = 0;
  int index = 0;
  for (const std::uint64_t seed : evaluation_seeds(options)) {
    const Episode e = rollout(env, seed, policy, rollout_options);
    result.seeds.push_back(seed);
    result.success.push_back(e.success);
    result.steps.push_back(static_cast<int>(e.num_steps()));
    result.successes += e.success;
    total_steps += static_cast<long>(e.num_steps());
    if (options.on_episode) options.on_episode(index, e);
    ++index;
  }
  result.episodes = static_cast<int>(result.seeds.size());
  result.success_rate = result.episodes ? static_cast<double>(result.successes) / result.episodes : 0.0;
  result.mean_steps = result.episodes ? static_cast<double>(total_steps) / result.episodes : 0.0;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace seil
