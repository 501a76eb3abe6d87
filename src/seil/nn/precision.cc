#include "seil/nn/precision.h"

#include <ATen/autocast_mode.h>

#include "seil/core/error.h"

namespace seil::nn {

void check_precision(const std::string& precision) {
  if (precision != "fp32" && precision != "bf16") {
    throw Error("unknown precision '" + precision + "' (known: fp32, bf16)");
  }
}

PrecisionScope::PrecisionScope(const std::string& precision, const torch::Device& device) : cuda_(device.is_cuda()) {
  check_precision(precision);
  const bool on = precision == "bf16";
  if (cuda_) {
    was_enabled_ = at::autocast::is_enabled();
    was_dtype_ = at::autocast::get_autocast_gpu_dtype();
    at::autocast::set_enabled(on);
    if (on) at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
  } else {
    was_enabled_ = at::autocast::is_cpu_enabled();
    was_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_cpu_enabled(on);
    if (on) at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  }
}

PrecisionScope::~PrecisionScope() {
  if (cuda_) {
    at::autocast::set_enabled(was_enabled_);
    at::autocast::set_autocast_gpu_dtype(was_dtype_);
  } else {
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
  }
  at::autocast::clear_cache();
}

torch::Tensor to_input_layout(const torch::Tensor& images, const std::string& precision) {
  return precision == "bf16" ? images.contiguous(torch::MemoryFormat::ChannelsLast) : images;
}

}  // namespace seil::nn
