// Training-step and inference cost of every policy at both protocols (docs/performance.md).
// Run: ./build/bench/seil_bench_train [--benchmark_filter=cpu]
#include <benchmark/benchmark.h>

#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"
#include "seil/train/train_config.h"

namespace seil {
namespace {

// One gradient step (forward, loss, backward, Adam) on random inputs of the protocol's shape.
// `precision` "" keeps the protocol's own.
void BM_TrainStep(benchmark::State& state, const std::string& method, const std::string& protocol,
                  const std::string& precision) {
  torch::set_num_threads(2);
  torch::manual_seed(0);
  train::TrainConfig c = train::make_train_config(method, protocol);
  if (!precision.empty()) c.precision = parse_enum<nn::Precision>(precision, "precision");
  auto policy = nn::make_policy(c.policy);
  policy->train();
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
  const int n = c.policy.input_size;
  const torch::Tensor x = torch::rand({c.batch_size, 2, n, n}) * 0.2;
  const torch::Tensor y = torch::rand({c.batch_size, 5}) * 2 - 1;
  for (auto _ : state) nn::train_step(*policy, adam, x, y, c.precision);
  state.counters["images_per_s"] = benchmark::Counter(c.batch_size, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["batch"] = c.batch_size;
}

// Batch-1 action selection in eval mode on one core (what each control step costs).
void BM_Act(benchmark::State& state, const std::string& method, const std::string& protocol,
            const std::string& precision) {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  train::TrainConfig c = train::make_train_config(method, protocol);
  if (!precision.empty()) c.precision = parse_enum<nn::Precision>(precision, "precision");
  auto policy = nn::make_policy(c.policy);
  policy->eval();
  torch::NoGradGuard no_grad;
  const int n = c.policy.input_size;
  const torch::Tensor x = nn::to_input_layout(torch::rand({1, 2, n, n}) * 0.2, c.precision);
  const nn::PrecisionScope scope(c.precision, torch::kCPU);
  for (auto _ : state) benchmark::DoNotOptimize(policy->act(x).data_ptr());
}

#define SEIL_POLICY_BENCH(method, protocol)                                                                    \
  BENCHMARK_CAPTURE(BM_TrainStep, method##_##protocol, #method, #protocol, "")->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Act, method##_##protocol, #method, #protocol, "")->Unit(benchmark::kMillisecond)

SEIL_POLICY_BENCH(seil, cpu);
// A/B of the cpu protocol's bf16 against fp32, and bf16 on the paper's network.
BENCHMARK_CAPTURE(BM_TrainStep, seil_cpu_fp32, "seil", "cpu", "fp32")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Act, seil_cpu_fp32, "seil", "cpu", "fp32")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrainStep, seil_paper_bf16, "seil", "paper", "bf16")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Act, seil_paper_bf16, "seil", "paper", "bf16")->Unit(benchmark::kMillisecond);
SEIL_POLICY_BENCH(cnn_bc, cpu);
SEIL_POLICY_BENCH(implicit_bc, cpu);
SEIL_POLICY_BENCH(seil, paper);
SEIL_POLICY_BENCH(cnn_bc, paper);
SEIL_POLICY_BENCH(implicit_bc, paper);

}  // namespace
}  // namespace seil
