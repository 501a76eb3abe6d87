#pragma once
// Numeric precision of the policy's convolutions. fp32 is exact (the equivariance tests
// run in it); "bf16" runs every convolution and matrix product in bfloat16 through CPU
// autocast, on channels-last inputs, which oneDNN maps to the AVX-512 BF16 units: about 2x
// less CPU per training step here (docs/performance.md). Weights, the optimiser and the
// loss stay fp32. On CUDA, "bf16" uses CUDA autocast the same way.
#include <torch/torch.h>

#include <optional>
#include <string>
#include <vector>

#include "seil/core/enum_names.h"

namespace seil::nn {

enum class Precision { kFp32, kBf16 };
const std::vector<EnumName<Precision>>& enum_names(Precision);

// Throws seil::Error unless `device` is "cpu", "cuda" or "cuda:N" (a saved config may name a
// CUDA device this machine lacks: only usable_device asks for one).
void check_device_name(const std::string& device);
// The device `device` names, present on this machine; throws seil::Error naming `what` otherwise.
torch::Device usable_device(const std::string& device, const std::string& what);

// While alive, runs the policy's forward at `precision` on `device`; restores the previous
// state (and drops autocast's cast cache) when it goes.
class PrecisionScope {
 public:
  PrecisionScope(Precision precision, const torch::Device& device);
  ~PrecisionScope();
  PrecisionScope(const PrecisionScope&) = delete;
  PrecisionScope& operator=(const PrecisionScope&) = delete;

 private:
  bool cuda_ = false;
  bool was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kFloat;
};

// The dtype autocast computes `device`'s convolutions in while it is on there (nullopt
// while it is off): eval-mode filter caches store their filters in it, so no forward casts
// them again.
std::optional<at::ScalarType> autocast_compute_dtype(const torch::Device& device);

// The input layout `precision` wants: channels-last for bf16 (oneDNN's preferred layout).
torch::Tensor to_input_layout(const torch::Tensor& images, Precision precision);

// Flush-to-zero and denormals-are-zero on the calling thread and on every thread of
// libtorch's intra-op pool (the x86 flags are per thread: at::set_flush_denormal alone
// reaches only the caller). Weights and Adam moments drift into denormal floats during a
// run, and arithmetic on them is slow on x86: a trained cpu-protocol fp32 step took 508 ms
// against 200 ms with the flags set (docs/performance.md). Call
// after torch::set_num_threads. Returns false where the CPU cannot flush.
bool set_flush_denormal_on_all_threads(bool on);

}  // namespace seil::nn
