#pragma once
// The random stream of a stochastic policy's action sampling (the implicit policy's
// derivative-free optimiser). Each thread can hold its own seeded stream: seeding it at the
// start of every episode makes an evaluation depend only on the episodes' seeds, not on
// which worker thread ran which episode. Unseeded threads use libtorch's global generator.
#include <torch/torch.h>

#include <cstdint>

namespace seil::nn {

// Seeds this thread's sampling stream (until clear_sampling_seed()).
void seed_sampling(std::uint64_t seed);
void clear_sampling_seed();

// Uniform [0, 1), standard normal and multinomial draws from this thread's stream. With a
// seeded stream the draws are made on the CPU and moved to `options`' device.
torch::Tensor sampling_rand(at::IntArrayRef sizes, const torch::TensorOptions& options);
torch::Tensor sampling_randn(at::IntArrayRef sizes, const torch::TensorOptions& options);
torch::Tensor sampling_multinomial(const torch::Tensor& probs, int64_t samples);

}  // namespace seil::nn
