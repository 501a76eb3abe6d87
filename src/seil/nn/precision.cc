#include "seil/nn/precision.h"

#include <ATen/Parallel.h>
#include <ATen/autocast_mode.h>
#include <torch/version.h>

#include <atomic>
#include <regex>

#include "seil/core/error.h"

namespace seil::nn {

const std::vector<EnumName<Precision>>& enum_names(Precision) {
  static const std::vector<EnumName<Precision>> names = {{Precision::kFp32, "fp32"}, {Precision::kBf16, "bf16"}};
  return names;
}

void check_device_name(const std::string& device) {
  if (!std::regex_match(device, std::regex("cpu|cuda(:[0-9]+)?"))) {
    throw Error("unknown device '" + device + "' (known: cpu, cuda, cuda:N)");
  }
}

torch::Device usable_device(const std::string& device, const std::string& what) {
  try {
    check_device_name(device);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  const torch::Device d(device);
  if (d.is_cuda() && !torch::cuda::is_available())
    throw Error(what + ": device " + device + " but no CUDA device here");
  return d;
}

// libtorch 2.4 replaced the per-device autocast functions by ones taking the device type;
// this is the one place that differs between Debian's 1.13 and a current 2.x.
namespace {
#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
bool autocast_enabled(bool cuda) { return at::autocast::is_autocast_enabled(cuda ? at::kCUDA : at::kCPU); }
at::ScalarType autocast_dtype(bool cuda) { return at::autocast::get_autocast_dtype(cuda ? at::kCUDA : at::kCPU); }
void set_autocast(bool cuda, bool on, at::ScalarType dtype) {
  at::autocast::set_autocast_enabled(cuda ? at::kCUDA : at::kCPU, on);
  at::autocast::set_autocast_dtype(cuda ? at::kCUDA : at::kCPU, dtype);
}
#else
bool autocast_enabled(bool cuda) { return cuda ? at::autocast::is_enabled() : at::autocast::is_cpu_enabled(); }
at::ScalarType autocast_dtype(bool cuda) {
  return cuda ? at::autocast::get_autocast_gpu_dtype() : at::autocast::get_autocast_cpu_dtype();
}
void set_autocast(bool cuda, bool on, at::ScalarType dtype) {
  if (cuda) {
    at::autocast::set_enabled(on);
    at::autocast::set_autocast_gpu_dtype(dtype);
  } else {
    at::autocast::set_cpu_enabled(on);
    at::autocast::set_autocast_cpu_dtype(dtype);
  }
}
#endif
}  // namespace

PrecisionScope::PrecisionScope(Precision precision, const torch::Device& device) : cuda_(device.is_cuda()) {
  was_enabled_ = autocast_enabled(cuda_);
  was_dtype_ = autocast_dtype(cuda_);
  const bool on = precision == Precision::kBf16;
  set_autocast(cuda_, on, on ? at::kBFloat16 : was_dtype_);
}

PrecisionScope::~PrecisionScope() {
  set_autocast(cuda_, was_enabled_, was_dtype_);
  at::autocast::clear_cache();
}

std::optional<at::ScalarType> autocast_compute_dtype(const torch::Device& device) {
  if (!autocast_enabled(device.is_cuda())) return std::nullopt;
  return autocast_dtype(device.is_cuda());
}

torch::Tensor to_input_layout(const torch::Tensor& images, Precision precision) {
  return precision == Precision::kBf16 ? images.contiguous(torch::MemoryFormat::ChannelsLast) : images;
}

bool set_flush_denormal_on_all_threads(bool on) {
  // One index per pool thread, grain 1: each thread of the team sets its own flags.
  std::atomic<bool> all{true};
  at::parallel_for(0, at::get_num_threads(), 1, [on, &all](int64_t, int64_t) {
    if (!at::globalContext().setFlushDenormal(on)) all = false;
  });
  return at::globalContext().setFlushDenormal(on) && all;
}

}  // namespace seil::nn
