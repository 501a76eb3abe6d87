#pragma once
// The passes of FieldBatchNorm on the CPU, one loop over the data each (d4_layers.h): per-field
// moments and gradient sums, the normalisation and its input gradient, for a B x F*|G| x H x W
// tensor, contiguous or channels-last, in fp32, fp64 or bf16. As ATen ops the same arithmetic
// took a dozen passes and fp32 copies of every bf16 map: the cpu protocol's training step went
// from 89 to 194 ms (docs/performance.md). Sums accumulate in double.
#include <torch/torch.h>

#include <utility>

namespace seil::nn::detail {

// Whether the fused passes take x (a CPU tensor in one of the two layouts and three dtypes).
bool field_kernels_apply(const torch::Tensor& x);

// Each field's mean and biased variance over the batch, its channels and pixels (fp64, two
// passes: the variance is taken about the mean, so a large mean costs it no digits).
std::pair<torch::Tensor, torch::Tensor> field_moments(const torch::Tensor& x, int64_t fields);

// y = (x - mean_f) * scale_f + shift_f, in x's dtype and layout (per-field fp64 vectors).
torch::Tensor field_affine(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& scale,
                           const torch::Tensor& shift);

// Per field: sum of dy and of dy * (x - mean_f) (fp64); dy in x's layout.
std::pair<torch::Tensor, torch::Tensor> field_gradient_sums(const torch::Tensor& dy, const torch::Tensor& x,
                                                            const torch::Tensor& mean);

// dx = a_f * dy + b_f * (x - mean_f) + c_f, in x's dtype and layout.
torch::Tensor field_input_gradient(const torch::Tensor& dy, const torch::Tensor& x, const torch::Tensor& mean,
                                   const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& c);

}  // namespace seil::nn::detail
