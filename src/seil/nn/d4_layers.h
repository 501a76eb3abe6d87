#pragma once
// Exactly C4- / D4-equivariant layers on the pixel grid (plain group convolution, p4 / p4m).
//
// Conventions (e2cnn's, so that weights and results compare with the reference code):
//  - Group element (j, k) = r^k f^j: first the left-right (column) flip if j = 1, then k
//    counter-clockwise quarter turns. Its element index is j * 4 + k (C4: j = 0, index k).
//    On an image it acts as torch::rot90(flip_LR^j(x), k, {-2, -1}), which is exactly
//    seil::D4Element{k, j == 1}.apply_image (core/d4.h).
//  - A regular field is |G| channels indexed by group element; the regular representation is
//    rho(g) e_h = e_{gh}, i.e. (g . v)[h] = v[g^-1 h]. Channels are field-major:
//    channel = field * |G| + element index.
//  - A feature map transforms as (g . x)(p) = rho(g) x(g^-1 p): spatial action on the last
//    two dims plus, for regular fields, the channel permutation of every field.
//
// Every dense filter is built from free weights by one precomputed index_select per forward in
// train mode and cached in eval mode (invalidated by train() and by any change of the weights).
#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <mutex>
#include <vector>

#include "seil/core/d4.h"

namespace seil::nn {

// C4 (order 4) or D4 (order 8) with its actions: multiplication table, the action on k x k
// filters and images, the regular, standard (2-d vector) and sign representations.
class GroupSpec {
 public:
  static GroupSpec cyclic4() { return GroupSpec(false); }
  static GroupSpec dihedral4() { return GroupSpec(true); }
  explicit GroupSpec(bool dihedral);

  bool dihedral() const { return dihedral_; }
  int order() const { return dihedral_ ? 8 : 4; }
  static int index(int reflect, int rotations) { return reflect * 4 + rotations; }
  int reflect(int e) const { return e / 4; }
  int rotations(int e) const { return e % 4; }
  D4Element element(int e) const { return D4Element{rotations(e), reflect(e) == 1}; }
  // The element list in index order (for C4 the first four of D4Element::all()).
  std::vector<D4Element> elements() const;

  int multiply(int a, int b) const { return table_[a][b]; }
  int inverse(int a) const { return inverse_[a]; }
  // Sign representation (det of the 2x2 matrix): +1 on rotations, -1 on reflections.
  int sign(int e) const { return reflect(e) ? -1 : 1; }
  // Standard representation on (d_row, d_col), row-major 2x2; equals D4Element::apply.
  std::array<int, 4> vector_matrix(int e) const;

  // act_e on a k x k filter (or any square image of side k) as a gather: out[s] = in[perm[s]].
  std::vector<int64_t> image_permutation(int e, int k) const;
  // Regular representation as a gather over one field's channels: (e . v)[h] = v[perm[h]].
  std::vector<int64_t> regular_permutation(int e) const;
  // Regular representation as a |G| x |G| permutation matrix (rho(e) e_h = e_{eh}), float64.
  torch::Tensor regular_matrix(int e) const;

 private:
  bool dihedral_;
  std::vector<std::vector<int>> table_;
  std::vector<int> inverse_;
};

// g . x for images / trivial fields: the spatial action on the last two dims (H == W).
torch::Tensor transform_trivial(const GroupSpec& group, int e, const torch::Tensor& x);
// g . x for regular fields on dim 1 (B x fields*|G| x H x W, or B x fields*|G|): spatial action
// plus the regular-representation permutation of every field's channels.
torch::Tensor transform_regular(const GroupSpec& group, int e, const torch::Tensor& x);

namespace detail {

// A conv2d whose dense filter (out_fields*|G|, in_channels, k, k) is a gather of free weights.
// The gather is one index_select along the free columns; its backward is a second gather plus a
// sum over the |G| filter orientations (much faster on CPU than index_select's scatter-add).
class GatheredConvImpl : public torch::nn::Module {
 public:
  torch::Tensor forward(const torch::Tensor& x);
  // The dense filter (in `format`) and the expanded bias (undefined if bias is off), built
  // or cached.
  torch::Tensor dense_filter(torch::MemoryFormat format = torch::MemoryFormat::Contiguous);
  torch::Tensor dense_bias();
  const GroupSpec& group() const { return group_; }
  int64_t out_fields() const { return out_fields_; }
  int64_t padding() const { return padding_; }
  int64_t kernel_size() const { return kernel_size_; }
  int64_t in_channels() const { return in_channels_; }  // dense input channels

  void train(bool on = true) override;
  // Parameters follow dtype and device; the integer gather indices follow only the device.
  void to(torch::Device device, torch::Dtype dtype, bool non_blocking = false) override;
  void to(torch::Dtype dtype, bool non_blocking = false) override;
  void to(torch::Device device, bool non_blocking = false) override;

  torch::Tensor weight;  // free weights: lifting (O, C, k, k), group conv (O, C, |G|, k, k)
  torch::Tensor bias;    // (O): one per output field, shared by its |G| channels

 protected:
  GatheredConvImpl(bool dihedral, int64_t out_fields, int64_t kernel_size, int64_t padding);
  // weight_shape: the free weights; gather[h * F + f] = free column of dense column f in the
  // filter of orientation h (each orientation block must be a permutation of the F columns).
  void setup(std::vector<int64_t> weight_shape, int64_t in_channels, const std::vector<int64_t>& gather,
             bool with_bias);

 private:
  torch::Tensor build_filter(torch::MemoryFormat format);
  torch::Tensor forward_as_product(const torch::Tensor& x);
  void invalidate_cache();

  GroupSpec group_;
  int64_t out_fields_;
  int64_t padding_;
  int64_t kernel_size_;
  int64_t in_channels_ = 0;
  torch::Tensor gather_;   // (|G| * F) long buffer
  torch::Tensor scatter_;  // (|G| * F) long buffer, the inverse per orientation block

  // Eval-mode cache, keyed on the weight storage and version so optimizer steps, loads and
  // dtype/device moves all invalidate it. Writes through weight.data() bypass the version
  // counter: call train() or eval() after those.
  struct CachedTensor {
    torch::Tensor value;
    const void* ptr = nullptr;
    int64_t version = 0;
  };
  std::mutex cache_mutex_;
  // One filter per memory format: an unpadded layer wants the plain one for a single image
  // (forward_as_product) and a channels-last one for a batch, and one slot would rebuild
  // the filter on every call when the two alternate.
  CachedTensor cached_filter_[2];  // [0]: contiguous, [1]: channels-last
  CachedTensor cached_bias_;
};

}  // namespace detail

struct LiftingConvOptions {
  LiftingConvOptions(int64_t in_channels, int64_t out_fields) : in_channels_(in_channels), out_fields_(out_fields) {}
  TORCH_ARG(int64_t, in_channels);  // trivial input channels
  TORCH_ARG(int64_t, out_fields);   // regular output fields (out_fields * |G| channels)
  TORCH_ARG(int64_t, kernel_size) = 3;
  TORCH_ARG(int64_t, padding) = 1;
  TORCH_ARG(bool, bias) = true;
  TORCH_ARG(bool, dihedral) = true;  // D4 if true, C4 otherwise
};

// Trivial -> regular: K[o, h, c] = act_h(W[o, c]).
class LiftingConvImpl : public detail::GatheredConvImpl {
 public:
  explicit LiftingConvImpl(const LiftingConvOptions& options);
  LiftingConvOptions options;
};
TORCH_MODULE(LiftingConv);

struct GroupConvOptions {
  GroupConvOptions(int64_t in_fields, int64_t out_fields) : in_fields_(in_fields), out_fields_(out_fields) {}
  TORCH_ARG(int64_t, in_fields);   // regular input fields
  TORCH_ARG(int64_t, out_fields);  // regular output fields
  TORCH_ARG(int64_t, kernel_size) = 3;
  TORCH_ARG(int64_t, padding) = 1;
  TORCH_ARG(bool, bias) = true;
  TORCH_ARG(bool, dihedral) = true;
};

// Regular -> regular: K[o, h, c, h'] = act_h(W[o, c, h^-1 h']).
class GroupConvImpl : public detail::GatheredConvImpl {
 public:
  explicit GroupConvImpl(const GroupConvOptions& options);
  GroupConvOptions options;
};
TORCH_MODULE(GroupConv);

// Max over each regular field's |G| channels: B x F*|G| x H x W -> B x F x H x W (trivial).
class GroupPoolImpl : public torch::nn::Module {
 public:
  explicit GroupPoolImpl(bool dihedral = true) : group_(dihedral) {}
  torch::Tensor forward(const torch::Tensor& x);

 private:
  GroupSpec group_;
};
TORCH_MODULE(GroupPool);

// Batch normalisation of regular fields (e2cnn's InnerBatchNorm): one mean and variance per
// field over the batch, the field's |G| channels and the pixels, and one scale and shift per
// field, so it commutes with the group action exactly. Running statistics (momentum 0.1,
// unbiased variance, as torch::nn::BatchNorm) serve in eval mode. Statistics accumulate in
// fp32 (fp64 for an fp64 input); the output keeps the input's dtype (bf16 under the cpu protocol's autocast).
class FieldBatchNormImpl : public torch::nn::Module {
 public:
  FieldBatchNormImpl(int64_t fields, bool dihedral = true);
  // x: B x fields*|G| x H x W (any memory format) -> the same shape and dtype.
  torch::Tensor forward(const torch::Tensor& x);

  // Precise statistics: from begin to end, each training-mode forward folds its batch into
  // the plain average of the batches since begin, in place of the momentum average, so that
  // eval mode sees the features of the current weights rather than a trail of earlier ones.
  void begin_precise_statistics();
  void end_precise_statistics();

  torch::Tensor weight, bias;               // (fields)
  torch::Tensor running_mean, running_var;  // buffers

 private:
  // (fields) -> (1, fields*|G|, 1, 1), each field's value on its |G| channels.
  torch::Tensor per_channel(const torch::Tensor& per_field) const;
  // The weight of the current batch in the running statistics.
  double momentum();
  int64_t fields_;
  int64_t order_;
  int64_t precise_batches_ = -1;  // batches folded in since begin_precise_statistics; -1: momentum
};
TORCH_MODULE(FieldBatchNorm);

struct ActionHeadOptions {
  explicit ActionHeadOptions(int64_t in_fields) : in_fields_(in_fields) {}
  TORCH_ARG(int64_t, in_fields);
  TORCH_ARG(bool, dihedral) = true;
};

// 1x1 regular fields -> the five linear (pre-tanh) action outputs [p_open, dx, dy, dz, dyaw]:
//  p_open, dz: trivial,  sum_f w_f sum_g v_f[g] / sqrt(|G|) + b;
//  (dx, dy):   the standard rep on (d_row, d_col), sqrt(2/|G|) sum_f sum_g rho(g) u_f v_f[g], u_f in R^2;
//  dyaw:       D4: sign rep, sum_f w_f sum_g sign(g) v_f[g] / sqrt(|G|), no bias; C4: trivial with bias.
// Each is the full space of equivariant linear maps from regular fields to that representation.
class ActionHeadImpl : public torch::nn::Module {
 public:
  explicit ActionHeadImpl(const ActionHeadOptions& options);
  // x: B x in_fields*|G| x 1 x 1 (or B x in_fields*|G|) -> B x 5, not squashed.
  torch::Tensor forward(const torch::Tensor& x);
  // The 5 x in_fields*|G| matrix and the 5 biases the forward applies.
  torch::Tensor dense_matrix();
  torch::Tensor dense_bias();

  ActionHeadOptions options;
  torch::Tensor scalar_weight;  // (3, F): rows p_open, dz, dyaw
  torch::Tensor vector_weight;  // (F, 2): u_f
  torch::Tensor bias;           // D4: (2) [p_open, dz]; C4: (3) [p_open, dz, dyaw]

 private:
  GroupSpec group_;
  torch::Tensor scalar_signs_;  // (3, |G|) buffer: 1/sqrt(|G|), times sign(g) in the D4 dyaw row
  torch::Tensor vector_rep_;    // (|G| * 2, 2) buffer: sqrt(2/|G|) rho_std(g) stacked
};
TORCH_MODULE(ActionHead);

}  // namespace seil::nn
