// Training-step and inference cost of every policy at both protocols (docs/performance.md).
// Run: ./build/bench/seil_bench_train [--benchmark_filter=cpu]
#include <benchmark/benchmark.h>

#include "seil/train/train_config.h"

namespace seil {
namespace {

// One gradient step (forward, loss, backward, Adam) on random inputs of the protocol's shape.
void BM_TrainStep(benchmark::State& state, const std::string& method, const std::string& protocol) {
  torch::set_num_threads(2);
  torch::manual_seed(0);
  const TrainConfig c = make_train_config(method, protocol);
  auto policy = nn::make_policy(c.policy);
  policy->train();
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
  const int n = c.policy.input_size;
  const torch::Tensor x = torch::rand({c.batch_size, 2, n, n}) * 0.2;
  const torch::Tensor y = torch::rand({c.batch_size, 5}) * 2 - 1;
  for (auto _ : state) {
    adam.zero_grad();
    const torch::Tensor loss = policy->loss(x, y);
    loss.backward();
    adam.step();
  }
  state.counters["images_per_s"] = benchmark::Counter(c.batch_size, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["batch"] = c.batch_size;
}

// Batch-1 action selection in eval mode on one core (what each control step costs).
void BM_Act(benchmark::State& state, const std::string& method, const std::string& protocol) {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  const TrainConfig c = make_train_config(method, protocol);
  auto policy = nn::make_policy(c.policy);
  policy->eval();
  torch::NoGradGuard no_grad;
  const int n = c.policy.input_size;
  const torch::Tensor x = torch::rand({1, 2, n, n}) * 0.2;
  for (auto _ : state) benchmark::DoNotOptimize(policy->act(x).data_ptr());
}

#define SEIL_POLICY_BENCH(method, protocol)                                                           \
  BENCHMARK_CAPTURE(BM_TrainStep, method##_##protocol, #method, #protocol)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Act, method##_##protocol, #method, #protocol)->Unit(benchmark::kMillisecond)

SEIL_POLICY_BENCH(seil, cpu);
SEIL_POLICY_BENCH(cnn_bc, cpu);
SEIL_POLICY_BENCH(implicit_bc, cpu);
SEIL_POLICY_BENCH(seil, paper);
SEIL_POLICY_BENCH(cnn_bc, paper);
SEIL_POLICY_BENCH(implicit_bc, paper);

}  // namespace
}  // namespace seil
