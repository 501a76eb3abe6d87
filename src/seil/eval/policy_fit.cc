#include "seil/eval/policy_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "seil/core/error.h"
#include "seil/nn/precision.h"

namespace seil::eval {

double DimensionFit::explained() const {
  if (!(label_variance > 0)) return std::numeric_limits<double>::quiet_NaN();
  return 1.0 - mse / label_variance;
}

double PolicyFit::mse() const {
  double sum = 0.0;
  for (const DimensionFit& d : dims) sum += d.mse;
  return sum / static_cast<double>(dims.size());
}

const std::array<const char*, 5>& action_dimension_names() {
  static const std::array<const char*, 5> names = {"p_open", "dx", "dy", "dz", "dyaw"};
  return names;
}

PolicyFit measure_policy_fit(nn::PolicyImpl& policy, const data::TrainingBuffer& buffer, const torch::Device& device,
                             nn::Precision precision, int batch_size) {
  if (buffer.size() == 0) throw Error("measure_policy_fit: the buffer holds no samples");
  if (batch_size < 1)
    throw Error("measure_policy_fit: batch_size must be at least 1, got " + std::to_string(batch_size));
  const bool was_training = policy.is_training();
  policy.eval();
  torch::NoGradGuard no_grad;
  const nn::PrecisionScope scope(precision, device);
  const int n = buffer.sample(0).image.size;
  std::array<double, 5> sum{}, sum_sq{}, err_sq{};
  std::vector<float> images;
  for (std::size_t start = 0; start < buffer.size(); start += batch_size) {
    const std::size_t end = std::min(buffer.size(), start + static_cast<std::size_t>(batch_size));
    const int64_t b = static_cast<int64_t>(end - start);
    images.assign(static_cast<std::size_t>(b) * 2 * n * n, 0.0f);
    for (std::size_t i = start; i < end; ++i) {
      const ObservationImage& image = buffer.sample(i).image;
      float* depth = images.data() + (i - start) * 2 * n * n;
      std::copy(image.depth_m.begin(), image.depth_m.end(), depth);
      std::fill(depth + n * n, depth + 2 * n * n, image.holding);
    }
    const torch::Tensor x = torch::from_blob(images.data(), {b, 2, n, n}, torch::kFloat32)
                                .to(device, /*non_blocking=*/false, /*copy=*/true);
    const torch::Tensor a = policy.act(nn::to_input_layout(x, precision)).to(torch::kCPU, torch::kFloat64).contiguous();
    const auto acc = a.accessor<double, 2>();
    for (std::size_t i = start; i < end; ++i) {
      const NormalizedAction& label = buffer.sample(i).action;
      for (int d = 0; d < 5; ++d) {
        const double y = label[d], e = acc[static_cast<int64_t>(i - start)][d] - y;
        sum[d] += y;
        sum_sq[d] += y * y;
        err_sq[d] += e * e;
      }
    }
  }
  if (was_training) policy.train();
  PolicyFit fit;
  fit.samples = static_cast<int>(buffer.size());
  for (int d = 0; d < 5; ++d) {
    const double mean = sum[d] / fit.samples;
    fit.dims[d].mse = err_sq[d] / fit.samples;
    fit.dims[d].label_variance = std::max(0.0, sum_sq[d] / fit.samples - mean * mean);
  }
  return fit;
}

}  // namespace seil::eval
