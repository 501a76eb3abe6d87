// The equivariant policy against a plain CNN of the same dense shape (same convolutions, pools
// and channel counts): train-mode forward, a full training step, and batch-1 eval inference.
//
// Configurations (the first benchmark argument):
//   0: 128 x 128, n_hidden 64, first_pool (the reference layout)
//   1:  64 x  64, n_hidden 32, no first pool (the CPU protocol candidate)
#include <benchmark/benchmark.h>
#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <string>
#include <vector>

#include "seil/nn/equivariant_policy.h"

namespace seil::nn {
namespace {

namespace F = torch::nn::functional;

// With --benchmark_repetitions: the fastest repetition, the least disturbed on a shared machine.
double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

EquivariantPolicyOptions config(int64_t index) {
  EquivariantPolicyOptions o;
  if (index == 1) {
    o.input_size = 64;
    o.n_hidden = 32;
    o.first_pool = false;
  }
  return o;
}

// The same stages with unconstrained torch::nn::Conv2d filters and a linear head.
class PlainPolicyImpl : public torch::nn::Module {
 public:
  explicit PlainPolicyImpl(const EquivariantPolicyOptions& o) : stages_(equivariant_layout(o)) {
    const int64_t n = o.dihedral ? 8 : 4;
    int64_t in = o.in_channels;
    for (std::size_t i = 0; i < stages_.size(); ++i) {
      const int64_t out = stages_[i].out_fields * n;
      convs_.push_back(
          register_module("conv" + std::to_string(i + 1),
                          torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).padding(stages_[i].padding))));
      in = out;
    }
    head_ = register_module("head", torch::nn::Linear(in, 5));
  }
  torch::Tensor forward(torch::Tensor x) {
    for (std::size_t i = 0; i < stages_.size(); ++i) {
      x = convs_[i]->forward(x);
      x.relu_();
      if (stages_[i].pool) x = F::max_pool2d(x, F::MaxPool2dFuncOptions(2));
    }
    return torch::tanh(head_->forward(x.flatten(1)));
  }

 private:
  std::vector<EquivariantStage> stages_;
  std::vector<torch::nn::Conv2d> convs_;
  torch::nn::Linear head_{nullptr};
};
TORCH_MODULE(PlainPolicy);

// libtorch does not forward set_num_threads to OpenBLAS, which batch-1 convolutions use.
void set_blas_threads(int n) {
  using Setter = void (*)(int);
  if (auto setter = reinterpret_cast<Setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) setter(n);
}

void set_threads(int n) {
  torch::set_num_threads(n);
  set_blas_threads(n);
}

template <typename Net>
void BM_TrainForward(benchmark::State& state) {
  set_threads(2);
  torch::manual_seed(0);
  const EquivariantPolicyOptions o = config(state.range(0));
  Net net(o);
  net->train();
  const torch::Tensor x = torch::randn({32, o.in_channels, o.input_size, o.input_size});
  for (auto _ : state) benchmark::DoNotOptimize(net->forward(x).data_ptr());
}
BENCHMARK_TEMPLATE(BM_TrainForward, EquivariantPolicy)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);
BENCHMARK_TEMPLATE(BM_TrainForward, PlainPolicy)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);

template <typename Net>
void BM_TrainStep(benchmark::State& state) {
  set_threads(2);
  torch::manual_seed(0);
  const EquivariantPolicyOptions o = config(state.range(0));
  Net net(o);
  net->train();
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  const torch::Tensor x = torch::randn({64, o.in_channels, o.input_size, o.input_size});
  const torch::Tensor target = torch::rand({64, 5}) * 1.6 - 0.8;
  for (auto _ : state) {
    adam.zero_grad();
    torch::Tensor loss = torch::mse_loss(net->forward(x), target);
    loss.backward();
    adam.step();
    benchmark::DoNotOptimize(loss.item<float>());
  }
}
BENCHMARK_TEMPLATE(BM_TrainStep, EquivariantPolicy)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);
BENCHMARK_TEMPLATE(BM_TrainStep, PlainPolicy)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);

// Dense filter expansion of all layers in train mode, the work the plain net does not do.
// range(1) = 1 adds its backward (the gradient gather from dense filters to free weights).
void BM_FilterExpansion(benchmark::State& state) {
  set_threads(2);
  EquivariantPolicy net(config(state.range(0)));
  std::vector<detail::GatheredConvImpl*> layers = {net->lift.get()};
  for (auto& c : net->convs) layers.push_back(c.get());
  std::vector<torch::Tensor> grads;
  for (auto* l : layers) grads.push_back(torch::randn_like(l->dense_filter()));
  for (auto _ : state) {
    std::vector<torch::Tensor> filters;
    for (auto* l : layers) filters.push_back(l->dense_filter());
    if (state.range(1) == 1) torch::autograd::backward(filters, grads);
    benchmark::DoNotOptimize(filters.back().data_ptr());
  }
}
BENCHMARK(BM_FilterExpansion)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);

// Batch-1 action selection on one thread, eval mode (cached filters). range(1): 0 fp32,
// 1 fp32 channels-last input, 2 bfloat16 weights and channels-last input (the counter: its largest
// deviation from fp32 over the five outputs, relative to the largest fp32 output).
template <typename Net>
void BM_Batch1Eval(benchmark::State& state) {
  set_threads(1);
  torch::manual_seed(0);
  const EquivariantPolicyOptions o = config(state.range(0));
  Net net(o);
  net->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor x = torch::rand({1, o.in_channels, o.input_size, o.input_size}) * 0.2;
  const torch::Tensor reference = net->forward(x);
  if (state.range(1) >= 1) x = x.contiguous(torch::MemoryFormat::ChannelsLast);
  if (state.range(1) == 2) {
    net->to(torch::kBFloat16);
    x = x.to(torch::kBFloat16);
  }
  const torch::Tensor out = net->forward(x);  // also fills the filter cache
  state.counters["rel_err_vs_fp32"] =
      (out.to(torch::kFloat32) - reference).abs().max().item<double>() / reference.abs().max().item<double>();
  for (auto _ : state) benchmark::DoNotOptimize(net->forward(x).data_ptr());
  set_threads(2);
}
BENCHMARK_TEMPLATE(BM_Batch1Eval, EquivariantPolicy)
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({0, 0})
    ->Args({0, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);
BENCHMARK_TEMPLATE(BM_Batch1Eval, PlainPolicy)
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->ComputeStatistics("min", min_of);

}  // namespace
}  // namespace seil::nn
