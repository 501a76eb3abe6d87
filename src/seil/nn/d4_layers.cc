#include "seil/nn/d4_layers.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "seil/nn/field_norm_kernels.h"
#include "seil/nn/precision.h"

namespace seil::nn {
namespace {

namespace F = torch::nn::functional;
using detail::field_affine;
using detail::field_gradient_sums;
using detail::field_input_gradient;
using detail::field_kernels_apply;
using detail::field_moments;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

torch::Tensor long_tensor(const std::vector<int64_t>& values, torch::Device device = torch::kCPU) {
  return torch::tensor(values, torch::TensorOptions().dtype(torch::kLong)).to(device);
}

// dense = w.index_select(1, gather). Every orientation block of `gather` is a permutation of
// w's columns, so the gradient is a gather by the inverse permutations plus a sum over the
// blocks; autograd's generic index_select backward (a column-wise scatter-add) is 3-6x slower.
struct OrientedGather : torch::autograd::Function<OrientedGather> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& w, const torch::Tensor& gather,
                               const torch::Tensor& scatter, int64_t blocks) {
    ctx->save_for_backward({scatter});
    ctx->saved_data["blocks"] = blocks;
    return w.index_select(1, gather);
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const torch::Tensor scatter = ctx->get_saved_variables()[0];
    const int64_t blocks = ctx->saved_data["blocks"].toInt();
    const torch::Tensor& grad = grad_outputs[0];
    torch::Tensor grad_w = grad.index_select(1, scatter).view({grad.size(0), blocks, -1}).sum(1);
    return {grad_w, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

// y = (x - mean_f) * rstd_f * weight_f + bias_f on each field's channels of an fp32 x, with the
// batch statistics' own gradient (the batch-norm backward, per field of |G| channels): the same
// as autograd through the moments, in a few fused passes instead of a dozen.
struct FieldNormFunction : torch::autograd::Function<FieldNormFunction> {
  static torch::Tensor expand(const torch::Tensor& per_field, int64_t order) {
    const int64_t fields = per_field.size(0);
    return per_field.unsqueeze(1).expand({fields, order}).reshape({1, fields * order, 1, 1});
  }

  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const torch::Tensor& mean, const torch::Tensor& rstd,
                               int64_t order) {
    ctx->save_for_backward({x, weight, mean, rstd});
    ctx->saved_data["order"] = order;
    const torch::Tensor scale = weight * rstd;
    return torch::addcmul(expand(bias - mean * scale, order), x, expand(scale, order));
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &mean = saved[2], &rstd = saved[3];
    const int64_t order = ctx->saved_data["order"].toInt(), fields = weight.size(0);
    const torch::Tensor dy = grad_outputs[0].to(x.scalar_type());
    const double n = static_cast<double>(x.numel() / fields);
    // Per field: sum dy and sum dy * xhat, the latter centred (sum dy x - mean sum dy would
    // cancel when the mean is large against the spread).
    const torch::Tensor centred = x - expand(mean, order);
    const torch::Tensor sum_dy = dy.sum({0, 2, 3}).view({fields, order}).sum(1);
    const torch::Tensor sum_dy_xhat = rstd * (dy * centred).sum({0, 2, 3}).view({fields, order}).sum(1);
    // dx = weight rstd (dy - sum_dy / n - xhat sum_dy_xhat / n).
    const torch::Tensor a = weight * rstd;
    const torch::Tensor b = -a * rstd * sum_dy_xhat / n;
    const torch::Tensor dx =
        torch::addcmul(torch::addcmul(expand(-a * sum_dy / n, order), centred, expand(b, order)), dy, expand(a, order));
    return {dx, sum_dy_xhat, sum_dy, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

// FieldNormFunction through the fused CPU passes (field_norm_kernels.h) on x as it comes, bf16
// included; mean and rstd are fp64.
struct FusedFieldNormFunction : torch::autograd::Function<FusedFieldNormFunction> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const torch::Tensor& mean, const torch::Tensor& rstd) {
    ctx->save_for_backward({x, weight, mean, rstd});
    return field_affine(x, mean, weight.to(torch::kFloat64) * rstd, bias);
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &mean = saved[2], &rstd = saved[3];
    const torch::Tensor dy = grad_outputs[0].to(x.scalar_type()).contiguous(x.suggest_memory_format());
    const double n = static_cast<double>(x.numel() / weight.numel());
    const auto [sum_dy, sum_dy_centred] = field_gradient_sums(dy, x, mean);
    const torch::Tensor sum_dy_xhat = rstd * sum_dy_centred;
    // dx = weight rstd (dy - sum_dy / n - xhat sum_dy_xhat / n).
    const torch::Tensor a = weight.to(torch::kFloat64) * rstd;
    const torch::Tensor dx = field_input_gradient(dy, x, mean, a, -a * rstd * sum_dy_xhat / n, -a * sum_dy / n);
    return {dx, sum_dy_xhat.to(weight.scalar_type()), sum_dy.to(weight.scalar_type()), torch::Tensor(),
            torch::Tensor()};
  }
};

// Cache key of a tensor's current contents: storage address and in-place version.
std::pair<const void*, int64_t> contents_key(const torch::Tensor& t) { return {t.data_ptr(), t._version()}; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// GroupSpec

GroupSpec::GroupSpec(bool dihedral) : dihedral_(dihedral) {
  const int n = order();
  table_.assign(n, std::vector<int>(n));
  inverse_.assign(n, 0);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      // (j1, k1)(j2, k2) = (j1 + j2, k1 + (-1)^j1 k2): r^k1 f^j1 r^k2 f^j2 with f r = r^-1 f.
      const int j = (reflect(a) + reflect(b)) % 2;
      const int k = ((rotations(a) + (reflect(a) ? -rotations(b) : rotations(b))) % 4 + 4) % 4;
      table_[a][b] = index(j, k);
    }
  }
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (table_[a][b] == 0) inverse_[a] = b;
}

std::vector<D4Element> GroupSpec::elements() const {
  std::vector<D4Element> out;
  for (int e = 0; e < order(); ++e) out.push_back(element(e));
  return out;
}

std::array<int, 4> GroupSpec::vector_matrix(int e) const {
  const auto [x0, y0] = element(e).apply(1.0, 0.0);  // image of the first basis vector: column 0
  const auto [x1, y1] = element(e).apply(0.0, 1.0);
  return {static_cast<int>(x0), static_cast<int>(x1), static_cast<int>(y0), static_cast<int>(y1)};
}

std::vector<int64_t> GroupSpec::image_permutation(int e, int k) const {
  // apply_image moves in[r, c] to out[g(r, c)], so applying it to the identity labelling gives,
  // at every output pixel, the input pixel it reads.
  std::vector<int64_t> iota(static_cast<std::size_t>(k) * k);
  std::iota(iota.begin(), iota.end(), 0);
  return element(e).apply_image(iota, k);
}

std::vector<int64_t> GroupSpec::regular_permutation(int e) const {
  std::vector<int64_t> perm(order());
  for (int h = 0; h < order(); ++h) perm[h] = multiply(inverse(e), h);
  return perm;
}

torch::Tensor GroupSpec::regular_matrix(int e) const {
  torch::Tensor m = torch::zeros({order(), order()}, torch::kFloat64);
  for (int h = 0; h < order(); ++h) m[multiply(e, h)][h] = 1.0;
  return m;
}

torch::Tensor transform_trivial(const GroupSpec& group, int e, const torch::Tensor& x) {
  TORCH_CHECK(x.dim() >= 2 && x.size(-1) == x.size(-2), "transform_trivial needs square images, got ", x.sizes());
  torch::Tensor y = group.reflect(e) ? x.flip({-1}) : x;
  return torch::rot90(y, group.rotations(e), {-2, -1});
}

torch::Tensor transform_regular(const GroupSpec& group, int e, const torch::Tensor& x) {
  const int64_t n = group.order();
  TORCH_CHECK(x.dim() >= 2 && x.size(1) % n == 0, "transform_regular needs fields*", n, " channels, got ", x.sizes());
  torch::Tensor y = x.dim() >= 4 ? transform_trivial(group, e, x) : x;
  const std::vector<int64_t> perm = group.regular_permutation(e);
  std::vector<int64_t> channels(x.size(1));
  for (int64_t c = 0; c < x.size(1); ++c) channels[c] = (c / n) * n + perm[c % n];
  return y.index_select(1, long_tensor(channels, x.device()));
}

// ---------------------------------------------------------------------------------------------
// GatheredConv

namespace detail {

GatheredConvImpl::GatheredConvImpl(bool dihedral, int64_t out_fields, int64_t kernel_size, int64_t padding)
    : group_(dihedral), out_fields_(out_fields), padding_(padding), kernel_size_(kernel_size) {
  if (out_fields <= 0 || kernel_size <= 0 || kernel_size % 2 == 0 || padding < 0)
    throw std::invalid_argument("group conv: need out_fields > 0, an odd kernel size > 0 and padding >= 0, got " +
                                std::to_string(out_fields) + ", " + std::to_string(kernel_size) + ", " +
                                std::to_string(padding));
}

void GatheredConvImpl::setup(std::vector<int64_t> weight_shape, int64_t in_channels, const std::vector<int64_t>& gather,
                             bool with_bias) {
  in_channels_ = in_channels;
  const int64_t kernel_size = kernel_size_;
  const int64_t blocks = group_.order();
  const int64_t columns = static_cast<int64_t>(gather.size()) / blocks;  // free columns F

  // Each orientation block must be a permutation of the F free columns (OrientedGather relies on
  // it); invert it for the backward gather.
  std::vector<int64_t> scatter(gather.size(), -1);
  for (int64_t h = 0; h < blocks; ++h) {
    for (int64_t f = 0; f < columns; ++f) {
      const int64_t source = gather[h * columns + f];
      TORCH_CHECK(source >= 0 && source < columns && scatter[h * columns + source] < 0, "gather is not a permutation");
      scatter[h * columns + source] = h * columns + f;
    }
  }

  // Every dense tap is one free weight, so the dense filter has the same N(0, 1 / fan_in) entries,
  // fan_in = dense input channels * k * k: unit incoming variance, like e2cnn's generalized He
  // init. He's 2 / fan_in grew the ReLU + max-pool features so much that the tanh outputs of the
  // policy often started (and stayed) saturated.
  const double stddev = std::sqrt(1.0 / static_cast<double>(in_channels * kernel_size * kernel_size));
  weight = register_parameter("weight", torch::randn(weight_shape) * stddev);
  if (with_bias) bias = register_parameter("bias", torch::zeros({out_fields_}));
  gather_ = register_buffer("gather", long_tensor(gather));
  scatter_ = register_buffer("scatter", long_tensor(scatter));
}

torch::Tensor GatheredConvImpl::build_filter(torch::MemoryFormat format) {
  const torch::Tensor flat = weight.view({out_fields_, -1});
  const torch::Tensor dense = torch::GradMode::is_enabled() && weight.requires_grad()
                                  ? OrientedGather::apply(flat, gather_, scatter_, group_.order())
                                  : flat.index_select(1, gather_);
  return dense.view({out_fields_ * group_.order(), in_channels_, kernel_size_, kernel_size_}).contiguous(format);
}

torch::Tensor GatheredConvImpl::dense_filter(torch::MemoryFormat format) {
  if (is_training()) return build_filter(format);
  // Cached in the dtype and layout the convolution will run in. Autocast does not cache
  // casts of tensors that are not trainable leaves, and the convolution copies a filter
  // whose layout differs from a channels-last input's: either would redo a pass over every
  // filter on each forward (2-5 ms of a 12 ms batch-1 action of the paper network).
  const torch::Dtype dtype = autocast_compute_dtype(weight.device()).value_or(weight.scalar_type());
  std::lock_guard<std::mutex> lock(cache_mutex_);
  const auto key = contents_key(weight);
  CachedTensor& slot = cached_filter_[format == torch::MemoryFormat::ChannelsLast ? 1 : 0];
  if (!slot.value.defined() || key.first != slot.ptr || key.second != slot.version ||
      slot.value.scalar_type() != dtype || !slot.value.is_contiguous(format)) {
    torch::NoGradGuard no_grad;
    slot.value = build_filter(format).to(dtype);
    std::tie(slot.ptr, slot.version) = key;
  }
  return slot.value;
}

torch::Tensor GatheredConvImpl::dense_bias() {
  if (!bias.defined()) return {};
  auto expand = [&] { return bias.unsqueeze(1).expand({out_fields_, group_.order()}).reshape({-1}); };
  if (is_training()) return expand();
  const torch::Dtype dtype = autocast_compute_dtype(bias.device()).value_or(bias.scalar_type());
  std::lock_guard<std::mutex> lock(cache_mutex_);
  const auto key = contents_key(bias);
  if (!cached_bias_.value.defined() || key.first != cached_bias_.ptr || key.second != cached_bias_.version ||
      cached_bias_.value.scalar_type() != dtype) {
    torch::NoGradGuard no_grad;
    cached_bias_.value = expand().to(dtype).contiguous();
    std::tie(cached_bias_.ptr, cached_bias_.version) = key;
  }
  return cached_bias_.value;
}

torch::Tensor GatheredConvImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(1) == in_channels_, "group conv expects B x ", in_channels_,
              " x H x W input, got ", x.sizes());
  if (!is_training() && x.size(0) == 1 && padding_ == 0) return forward_as_product(x);
  // A channels-last input gets a channels-last filter (the convolution would copy it so).
  const torch::Tensor filter = dense_filter(x.suggest_memory_format());
  return F::conv2d(x, filter, F::Conv2dFuncOptions().bias(dense_bias()).padding(padding_));
}

// One image through an unpadded layer (the reference layout's last two: 6 x 6 and 1 x 1
// outputs of 1024- and 512-channel filters) is faster as one matrix product over its
// patches than through oneDNN's batch-1 convolution: 1.58 against 2.13 ms and 0.17 against
// 0.60 ms in bf16 on 2 threads (docs/performance.md). The padded layers are faster as
// convolutions (1.7 against 2.8 ms for the 8 x 8 one).
torch::Tensor GatheredConvImpl::forward_as_product(const torch::Tensor& x) {
  const int64_t k = kernel_size_, h = x.size(2) - k + 1, w = x.size(3) - k + 1;
  const torch::Tensor filter = dense_filter();
  const torch::Tensor patches = F::unfold(x.contiguous(), F::UnfoldFuncOptions({k, k}))[0];  // C k k x h w
  torch::Tensor y = torch::matmul(filter.view({filter.size(0), -1}), patches);
  if (bias.defined()) y = y + dense_bias().unsqueeze(1);
  return y.view({1, filter.size(0), h, w}).contiguous(x.suggest_memory_format());
}

void GatheredConvImpl::invalidate_cache() {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  for (CachedTensor* c : {&cached_filter_[0], &cached_filter_[1], &cached_bias_}) *c = CachedTensor{};
}

void GatheredConvImpl::train(bool on) {
  torch::nn::Module::train(on);
  invalidate_cache();
}

// torch::nn::Module::to would also cast the long gather indices to a floating dtype.
void GatheredConvImpl::to(torch::Device device, torch::Dtype dtype, bool non_blocking) {
  for (auto& p : parameters(/*recurse=*/false)) p.set_data(p.to(device, dtype, non_blocking));
  for (auto& b : buffers(/*recurse=*/false)) b.set_data(b.to(device, b.scalar_type(), non_blocking));
  invalidate_cache();
}

void GatheredConvImpl::to(torch::Dtype dtype, bool non_blocking) { to(weight.device(), dtype, non_blocking); }

void GatheredConvImpl::to(torch::Device device, bool non_blocking) { to(device, weight.scalar_type(), non_blocking); }

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// LiftingConv / GroupConv

LiftingConvImpl::LiftingConvImpl(const LiftingConvOptions& opts)
    : GatheredConvImpl(opts.dihedral(), opts.out_fields(), opts.kernel_size(), opts.padding()), options(opts) {
  const GroupSpec& g = group();
  const int64_t c_in = options.in_channels(), k = options.kernel_size(), taps = k * k;
  if (c_in <= 0) throw std::invalid_argument("LiftingConv: in_channels must be positive");
  // Dense columns of orientation h: (c, s) reads W[o, c, src_h(s)].
  std::vector<int64_t> gather;
  gather.reserve(g.order() * c_in * taps);
  for (int h = 0; h < g.order(); ++h) {
    const std::vector<int64_t> src = g.image_permutation(h, static_cast<int>(k));
    for (int64_t c = 0; c < c_in; ++c)
      for (int64_t s = 0; s < taps; ++s) gather.push_back(c * taps + src[s]);
  }
  setup({options.out_fields(), c_in, k, k}, c_in, gather, options.bias());
}

GroupConvImpl::GroupConvImpl(const GroupConvOptions& opts)
    : GatheredConvImpl(opts.dihedral(), opts.out_fields(), opts.kernel_size(), opts.padding()), options(opts) {
  const GroupSpec& g = group();
  const int64_t n = g.order(), c_in = options.in_fields(), k = options.kernel_size(), taps = k * k;
  if (c_in <= 0) throw std::invalid_argument("GroupConv: in_fields must be positive");
  // Dense columns of orientation h: (c, h', s) reads W[o, c, h^-1 h', src_h(s)].
  std::vector<int64_t> gather;
  gather.reserve(n * c_in * n * taps);
  for (int h = 0; h < n; ++h) {
    const std::vector<int64_t> src = g.image_permutation(h, static_cast<int>(k));
    for (int64_t c = 0; c < c_in; ++c)
      for (int hp = 0; hp < n; ++hp) {
        const int64_t m = g.multiply(g.inverse(h), hp);
        for (int64_t s = 0; s < taps; ++s) gather.push_back((c * n + m) * taps + src[s]);
      }
  }
  setup({options.out_fields(), c_in, n, k, k}, c_in * n, gather, options.bias());
}

// ---------------------------------------------------------------------------------------------
// GroupPool

torch::Tensor GroupPoolImpl::forward(const torch::Tensor& x) {
  const int64_t n = group_.order();
  TORCH_CHECK(x.dim() == 4 && x.size(1) % n == 0, "GroupPool expects B x fields*", n, " x H x W, got ", x.sizes());
  return x.view({x.size(0), x.size(1) / n, n, x.size(2), x.size(3)}).amax(2);
}

// ---------------------------------------------------------------------------------------------
// FieldBatchNorm

FieldBatchNormImpl::FieldBatchNormImpl(int64_t fields, bool dihedral)
    : fields_(fields), order_(GroupSpec(dihedral).order()) {
  if (fields <= 0) throw std::invalid_argument("FieldBatchNorm: fields must be positive");
  weight = register_parameter("weight", torch::ones({fields}));
  bias = register_parameter("bias", torch::zeros({fields}));
  running_mean = register_buffer("running_mean", torch::zeros({fields}));
  running_var = register_buffer("running_var", torch::ones({fields}));
}

torch::Tensor FieldBatchNormImpl::per_channel(const torch::Tensor& per_field) const {
  return per_field.unsqueeze(1).expand({fields_, order_}).reshape({1, fields_ * order_, 1, 1});
}

void FieldBatchNormImpl::begin_precise_statistics() { precise_batches_ = 0; }
void FieldBatchNormImpl::end_precise_statistics() { precise_batches_ = -1; }

double FieldBatchNormImpl::momentum() {
  if (precise_batches_ < 0) return 0.1;
  return 1.0 / static_cast<double>(++precise_batches_);
}

torch::Tensor FieldBatchNormImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(1) == fields_ * order_, "FieldBatchNorm expects B x ", fields_ * order_,
              " x H x W, got ", x.sizes());
  constexpr double kEps = 1e-5;
  const int64_t n = x.numel() / fields_;  // elements per field
  const double unbiased = static_cast<double>(n) / std::max<int64_t>(1, n - 1);
  if (field_kernels_apply(x)) {
    if (!is_training()) {
      const torch::Tensor rstd = (running_var.to(torch::kFloat64) + kEps).rsqrt();
      return field_affine(x, running_mean, weight.to(torch::kFloat64) * rstd, bias);
    }
    torch::Tensor mean, var;
    {
      torch::NoGradGuard no_grad;
      std::tie(mean, var) = field_moments(x, fields_);
      const double w = momentum();
      running_mean.mul_(1 - w).add_(mean.to(running_mean.scalar_type()), w);
      running_var.mul_(1 - w).add_((var * unbiased).to(running_var.scalar_type()), w);
    }
    return FusedFieldNormFunction::apply(x, weight, bias, mean, (var + kEps).rsqrt());
  }
  // In fp32 whatever the input: in bf16, the mean of a field whose mean is large against its
  // spread (the floor's response is) would be off by a good part of that spread.
  const torch::Tensor xf = x.scalar_type() == torch::kFloat64 ? x : x.to(torch::kFloat32);
  if (!is_training()) {
    const torch::Tensor scale = weight / (running_var + kEps).sqrt();
    return torch::addcmul(per_channel(bias - running_mean * scale), xf, per_channel(scale)).to(x.scalar_type());
  }
  torch::Tensor mean, var;
  {
    // Each field's moments from its channels' (one fused pass).
    torch::NoGradGuard no_grad;
    const auto [channel_var, channel_mean] = torch::var_mean(xf, {0, 2, 3}, /*unbiased=*/false);
    const torch::Tensor m = channel_mean.view({fields_, order_});
    mean = m.mean(1);
    // Within the channels, plus between their means: no difference of large squares.
    var = channel_var.view({fields_, order_}).mean(1) + (m - mean.unsqueeze(1)).square().mean(1);
    const double w = momentum();
    running_mean.mul_(1 - w).add_(mean, w);
    running_var.mul_(1 - w).add_(var * unbiased, w);
  }
  return FieldNormFunction::apply(xf, weight, bias, mean, (var + kEps).rsqrt(), order_).to(x.scalar_type());
}

// ---------------------------------------------------------------------------------------------
// ActionHead

ActionHeadImpl::ActionHeadImpl(const ActionHeadOptions& opts) : options(opts), group_(opts.dihedral()) {
  const int64_t fields = options.in_fields(), n = group_.order();
  if (fields <= 0) throw std::invalid_argument("ActionHead: in_fields must be positive");
  // e2cnn's normalization of these maps: sums over g scaled by
  // 1/sqrt(|G|) (vector: sqrt(2/|G|)), so one weight moves an output no faster than in a plain
  // linear layer. The weights start at 0.1 x e2cnn's init, N(0, 0.01/F) (vector: 0.01/(2F)):
  // the trivial outputs see the large positive mean of the ReLU features, and at full scale they
  // often started in the flat part of the tanh, where MSE training stalls.
  const double f = static_cast<double>(fields);
  scalar_weight = register_parameter("scalar_weight", torch::randn({3, fields}) * (0.1 / std::sqrt(f)));
  vector_weight = register_parameter("vector_weight", torch::randn({fields, 2}) * (0.1 / std::sqrt(2.0 * f)));
  bias = register_parameter("bias", torch::zeros({group_.dihedral() ? 2 : 3}));

  const double scalar_scale = 1.0 / std::sqrt(static_cast<double>(n));
  const double vector_scale = std::sqrt(2.0 / static_cast<double>(n));
  torch::Tensor signs = torch::full({3, n}, scalar_scale);
  torch::Tensor rep = torch::zeros({n * 2, 2});
  for (int e = 0; e < n; ++e) {
    if (group_.dihedral()) signs[2][e] = scalar_scale * group_.sign(e);
    const std::array<int, 4> m = group_.vector_matrix(e);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) rep[e * 2 + i][j] = vector_scale * m[i * 2 + j];
  }
  scalar_signs_ = register_buffer("scalar_signs", signs);
  vector_rep_ = register_buffer("vector_rep", rep);
}

torch::Tensor ActionHeadImpl::dense_matrix() {
  const int64_t fields = options.in_fields(), n = group_.order();
  // Trivial rows: w_f / sqrt(|G|) on every channel of field f; the sign row times sign(g).
  const torch::Tensor scalar = (scalar_weight.unsqueeze(2) * scalar_signs_.unsqueeze(1)).reshape({3, fields * n});
  // Vector rows: column (f, g) = rho_std(g) u_f, so sum_g rho(g) u_f v_f[g] transforms by rho(g0).
  const torch::Tensor vec = torch::matmul(vector_rep_, vector_weight.t()).view({n, 2, fields}).permute({1, 2, 0});
  return torch::cat({scalar.narrow(0, 0, 1), vec.reshape({2, fields * n}), scalar.narrow(0, 1, 2)}, 0);
}

torch::Tensor ActionHeadImpl::dense_bias() {
  // Only trivial outputs may have a bias: a constant vector or sign-rep offset is not equivariant.
  const torch::Tensor zeros = torch::zeros({2}, bias.options());
  if (group_.dihedral()) return torch::cat({bias.narrow(0, 0, 1), zeros, bias.narrow(0, 1, 1), zeros.narrow(0, 0, 1)});
  return torch::cat({bias.narrow(0, 0, 1), zeros, bias.narrow(0, 1, 2)});
}

torch::Tensor ActionHeadImpl::forward(const torch::Tensor& x) {
  const int64_t channels = options.in_fields() * group_.order();
  TORCH_CHECK((x.dim() == 2 || (x.dim() == 4 && x.size(2) == 1 && x.size(3) == 1)) && x.size(1) == channels,
              "ActionHead expects B x ", channels, " x 1 x 1 features, got ", x.sizes());
  return F::linear(x.reshape({x.size(0), channels}), dense_matrix(), dense_bias());
}

}  // namespace seil::nn
