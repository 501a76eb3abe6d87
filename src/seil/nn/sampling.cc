#include "seil/nn/sampling.h"

#include <ATen/CPUGeneratorImpl.h>

#include <optional>

namespace seil::nn {
namespace {

thread_local std::optional<at::Generator> stream;

}  // namespace

void seed_sampling(std::uint64_t seed) { stream = at::make_generator<at::CPUGeneratorImpl>(seed); }

void clear_sampling_seed() { stream.reset(); }

torch::Tensor sampling_rand(at::IntArrayRef sizes, const torch::TensorOptions& options) {
  if (!stream) return torch::rand(sizes, options);
  return torch::rand(sizes, *stream, options.device(torch::kCPU)).to(options.device());
}

torch::Tensor sampling_randn(at::IntArrayRef sizes, const torch::TensorOptions& options) {
  if (!stream) return torch::randn(sizes, options);
  return torch::randn(sizes, *stream, options.device(torch::kCPU)).to(options.device());
}

torch::Tensor sampling_multinomial(const torch::Tensor& probs, int64_t samples) {
  if (!stream) return torch::multinomial(probs, samples, /*replacement=*/true);
  return torch::multinomial(probs.to(torch::kCPU), samples, /*replacement=*/true, *stream).to(probs.device());
}

}  // namespace seil::nn
