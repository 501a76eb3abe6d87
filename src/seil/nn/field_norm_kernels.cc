#include "seil/nn/field_norm_kernels.h"

#include <ATen/Dispatch.h>
#include <ATen/Parallel.h>

#include <array>
#include <mutex>
#include <type_traits>
#include <vector>

namespace seil::nn::detail {
namespace {

// Where the channel of an element is: kPlanes (contiguous NCHW): outer = B*C planes of
// inner = H*W pixels of one channel; kRows (channels-last): outer = B*H*W pixels of inner = C
// channels.
enum class Layout { kPlanes, kRows };

struct Walk {
  Layout layout;
  int64_t channels, outer, inner;
  int64_t channel_of_outer(int64_t o) const { return o % channels; }
};

Walk walk_of(const torch::Tensor& x) {
  const int64_t b = x.size(0), c = x.size(1), hw = x.size(2) * x.size(3);
  if (x.is_contiguous()) return {Layout::kPlanes, c, b * c, hw};
  return {Layout::kRows, c, b * hw, c};
}

// Per-channel values of per-field ones.
std::vector<double> per_channel(const torch::Tensor& per_field, int64_t channels) {
  const torch::Tensor f = per_field.to(torch::kFloat64).contiguous();
  const int64_t order = channels / f.numel();
  std::vector<double> out(channels);
  for (int64_t c = 0; c < channels; ++c) out[c] = f.data_ptr<double>()[c / order];
  return out;
}

// Per-field sums of per-channel ones.
torch::Tensor per_field(const std::vector<double>& channel_sums, int64_t fields) {
  const int64_t order = static_cast<int64_t>(channel_sums.size()) / fields;
  torch::Tensor out = torch::zeros({fields}, torch::kFloat64);
  for (std::size_t c = 0; c < channel_sums.size(); ++c) out.data_ptr<double>()[c / order] += channel_sums[c];
  return out;
}

// K per-channel sums of term(channel, x, y) over all elements, in double; y may be null.
template <int K, typename scalar_t, typename Term>
std::array<std::vector<double>, K> channel_sums(const Walk& w, const scalar_t* x, const scalar_t* y, Term term) {
  std::array<std::vector<double>, K> total;
  for (auto& t : total) t.assign(w.channels, 0.0);
  std::mutex mutex;
  at::parallel_for(0, w.outer, 1, [&](int64_t begin, int64_t end) {
    std::array<std::vector<double>, K> acc;
    for (auto& a : acc) a.assign(w.channels, 0.0);
    for (int64_t o = begin; o < end; ++o) {
      const scalar_t* xo = x + o * w.inner;
      const scalar_t* yo = y ? y + o * w.inner : nullptr;
      if (w.layout == Layout::kRows) {
        for (int64_t c = 0; c < w.inner; ++c) {
          const auto t = term(c, xo[c], yo ? yo[c] : scalar_t(0));
          for (int k = 0; k < K; ++k) acc[k][c] += t[k];
        }
      } else {
        const int64_t c = w.channel_of_outer(o);
        std::array<double, K> plane{};
        for (int64_t i = 0; i < w.inner; ++i) {
          const auto t = term(c, xo[i], yo ? yo[i] : scalar_t(0));
          for (int k = 0; k < K; ++k) plane[k] += t[k];
        }
        for (int k = 0; k < K; ++k) acc[k][c] += plane[k];
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    for (int k = 0; k < K; ++k)
      for (int64_t c = 0; c < w.channels; ++c) total[k][c] += acc[k][c];
  });
  return total;
}

// out = map(channel, x, y) elementwise; y may be null.
template <typename scalar_t, typename Map>
void channel_map(const Walk& w, const scalar_t* x, const scalar_t* y, scalar_t* out, Map map) {
  at::parallel_for(0, w.outer, 1, [&](int64_t begin, int64_t end) {
    for (int64_t o = begin; o < end; ++o) {
      const int64_t base = o * w.inner;
      if (w.layout == Layout::kRows) {
        for (int64_t c = 0; c < w.inner; ++c) out[base + c] = map(c, x[base + c], y ? y[base + c] : scalar_t(0));
      } else {
        const int64_t c = w.channel_of_outer(o);
        for (int64_t i = 0; i < w.inner; ++i) out[base + i] = map(c, x[base + i], y ? y[base + i] : scalar_t(0));
      }
    }
  });
}

// Arithmetic per element in float, in double for double data.
template <typename scalar_t>
using compute_t = std::conditional_t<std::is_same_v<scalar_t, double>, double, float>;

// Per-channel values of per-field ones, in the per-element arithmetic's type.
template <typename scalar_t>
std::vector<compute_t<scalar_t>> channel_values(const torch::Tensor& per_field_values, int64_t channels) {
  const std::vector<double> v = per_channel(per_field_values, channels);
  return std::vector<compute_t<scalar_t>>(v.begin(), v.end());
}

#define SEIL_FIELD_DISPATCH(x, ...) \
  AT_DISPATCH_FLOATING_TYPES_AND(at::kBFloat16, (x).scalar_type(), "field_norm", __VA_ARGS__)

}  // namespace

bool field_kernels_apply(const torch::Tensor& x) {
  const auto t = x.scalar_type();
  return x.device().is_cpu() && x.dim() == 4 &&
         (t == torch::kFloat32 || t == torch::kFloat64 || t == torch::kBFloat16) &&
         (x.is_contiguous() || x.is_contiguous(torch::MemoryFormat::ChannelsLast));
}

std::pair<torch::Tensor, torch::Tensor> field_moments(const torch::Tensor& x, int64_t fields) {
  const Walk w = walk_of(x);
  const double n = static_cast<double>(x.numel()) / fields;  // elements per field
  torch::Tensor mean, var;
  SEIL_FIELD_DISPATCH(x, [&] {
    using acc = compute_t<scalar_t>;
    const scalar_t* data = x.data_ptr<scalar_t>();
    const auto sums = channel_sums<1>(w, data, static_cast<const scalar_t*>(nullptr),
                                      [](int64_t, scalar_t v, scalar_t) { return std::array<double, 1>{double(v)}; });
    mean = per_field(sums[0], fields) / n;
    const std::vector<acc> m = channel_values<scalar_t>(mean, w.channels);
    const auto squares =
        channel_sums<1>(w, data, static_cast<const scalar_t*>(nullptr), [&m](int64_t c, scalar_t v, scalar_t) {
          const acc d = static_cast<acc>(v) - m[c];
          return std::array<double, 1>{double(d * d)};
        });
    var = per_field(squares[0], fields) / n;
  });
  return {mean, var};
}

torch::Tensor field_affine(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& scale,
                           const torch::Tensor& shift) {
  return field_input_gradient(torch::Tensor(), x, mean, torch::Tensor(), scale, shift);
}

std::pair<torch::Tensor, torch::Tensor> field_gradient_sums(const torch::Tensor& dy, const torch::Tensor& x,
                                                            const torch::Tensor& mean) {
  const Walk w = walk_of(x);
  const int64_t fields = mean.numel();
  torch::Tensor sum_dy, sum_dy_centred;
  SEIL_FIELD_DISPATCH(x, [&] {
    using acc = compute_t<scalar_t>;
    const auto m = channel_values<scalar_t>(mean, w.channels);
    const auto sums =
        channel_sums<2>(w, x.data_ptr<scalar_t>(), dy.data_ptr<scalar_t>(), [&m](int64_t c, scalar_t v, scalar_t g) {
          const acc gf = static_cast<acc>(g);
          return std::array<double, 2>{double(gf), double(gf * (static_cast<acc>(v) - m[c]))};
        });
    sum_dy = per_field(sums[0], fields);
    sum_dy_centred = per_field(sums[1], fields);
  });
  return {sum_dy, sum_dy_centred};
}

torch::Tensor field_input_gradient(const torch::Tensor& dy, const torch::Tensor& x, const torch::Tensor& mean,
                                   const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& c) {
  const Walk w = walk_of(x);
  torch::Tensor out = torch::empty_like(x);
  SEIL_FIELD_DISPATCH(x, [&] {
    using acc = compute_t<scalar_t>;
    const auto m = channel_values<scalar_t>(mean, w.channels);
    const auto bc = channel_values<scalar_t>(b, w.channels);
    const auto cc = channel_values<scalar_t>(c, w.channels);
    if (!dy.defined()) {  // field_affine: no dy term
      channel_map(w, x.data_ptr<scalar_t>(), static_cast<const scalar_t*>(nullptr), out.data_ptr<scalar_t>(),
                  [&](int64_t ch, scalar_t v, scalar_t) {
                    return static_cast<scalar_t>(bc[ch] * (static_cast<acc>(v) - m[ch]) + cc[ch]);
                  });
      return;
    }
    const auto ac = channel_values<scalar_t>(a, w.channels);
    channel_map(
        w, x.data_ptr<scalar_t>(), dy.data_ptr<scalar_t>(), out.data_ptr<scalar_t>(),
        [&](int64_t ch, scalar_t v, scalar_t g) {
          return static_cast<scalar_t>(ac[ch] * static_cast<acc>(g) + bc[ch] * (static_cast<acc>(v) - m[ch]) + cc[ch]);
        });
  });
  return out;
}

}  // namespace seil::nn::detail
