#pragma once
// The SEIL policy (the reference code's network, docs/method.md): an exactly D4- (or C4-) equivariant
// CNN from the B x 2 x S x S observation to the action [p_open, dx, dy, dz, dyaw] in [-1, 1].
//
// Under g in D4 acting on the image (seil::D4Element::apply_image on every channel), the output
// transforms as (dx, dy) -> g.apply(dx, dy), dyaw -> g.yaw_sign() * dyaw, p_open and dz
// unchanged (for C4, dyaw is invariant too). Image rows are world +x and columns world +y, so
// (dx, dy) = (d_row, d_col).
//
// Layout, with n = n_hidden regular fields of |G| channels each (n = 64: 8/16/32/64/128/64/64):
//   lifting 3x3 p1 -> n/8, ReLU, [maxpool 2 if first_pool]
//   3x3 p1 -> n/4, ReLU, pool;  3x3 p1 -> n/2, ReLU, pool;  3x3 p1 -> n, ReLU, pool   (-> 8x8)
//   3x3 p1 -> 2n, ReLU;  3x3 p0 -> n, ReLU, pool (6 -> 3);  3x3 p0 -> n, ReLU (3 -> 1)
//   1x1 head -> [p_open, dx, dy, dz, dyaw], tanh.
// With field_norm, each conv is followed by a FieldBatchNorm before its ReLU.
// The four pooled stages must end at exactly 8x8: input_size 128 with first_pool, 64 without.
//
// Init: every conv draws its free weights from N(0, 1 / fan_in), fan_in = dense input channels
// * 3 * 3 (each dense tap is one free weight; unit incoming variance as in e2cnn's generalized He
// init, whose basis differs), biases 0; the head starts at 0.1 x e2cnn's head init, so the
// initial actions are small. He's 2 / fan_in plus a full-size head often started the tanh
// outputs saturated, and a fixed-batch fit then stalled (measured: 16/16 seeds fit with this init).
#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "seil/nn/d4_layers.h"

namespace seil::nn {

struct EquivariantPolicyOptions {
  int input_size = 128;
  int in_channels = 2;
  int n_hidden = 64;  // a positive multiple of 8
  bool dihedral = true;
  bool first_pool = true;
  // Batch-normalise every stage's fields before its ReLU (FieldBatchNorm). Without it, the
  // floor's depth, the same at every pixel, passes every stage as a response the same for all
  // group elements, the orientation-dependent part of the final fields that (dx, dy) reads is
  // 1e-4 of their energy or less, and on some seeds the planar move is never learned
  // (docs/method.md, "Why some seeds did not learn").
  bool field_norm = false;
};

// One conv stage of the layout: conv (kernel 3), ReLU, then an optional 2x2 max pool.
struct EquivariantStage {
  int64_t out_fields;
  int64_t padding;
  bool pool;
  int64_t in_size;   // spatial side before the conv
  int64_t out_size;  // after the conv and the pool
};

// The seven stages for `options`; throws std::invalid_argument unless the layout ends at 1x1
// with every pooled map of even side (needed for exact equivariance).
std::vector<EquivariantStage> equivariant_layout(const EquivariantPolicyOptions& options);

class EquivariantPolicyImpl : public torch::nn::Module {
 public:
  explicit EquivariantPolicyImpl(const EquivariantPolicyOptions& options = {});

  // x: B x in_channels x input_size x input_size -> B x 5 = tanh([p_open, dx, dy, dz, dyaw]):
  // the reference's head, for the layer tests and kernels; policies act through head_output
  // and PolicyConfig::output (nn/policy.h).
  torch::Tensor forward(const torch::Tensor& x);
  // The same before the tanh.
  torch::Tensor head_output(const torch::Tensor& x);
  // The regular fields before the head: B x n_hidden*|G| x 1 x 1. `each_stage`, if given, sees
  // every stage's output after its ReLU, before its pooling (the collapse probe counts live fields).
  using StageObserver = std::function<void(std::size_t stage, const torch::Tensor& fields)>;
  torch::Tensor features(const torch::Tensor& x, const StageObserver& each_stage = {});

  const EquivariantPolicyOptions& options() const { return options_; }
  const GroupSpec& group() const { return group_; }
  const std::vector<EquivariantStage>& stages() const { return stages_; }

  LiftingConv lift{nullptr};
  std::vector<GroupConv> convs;       // stages 2..7, registered as conv2 .. conv7
  std::vector<FieldBatchNorm> norms;  // with field_norm: one per stage, registered as norm1 .. norm7
  ActionHead head{nullptr};

 private:
  EquivariantPolicyOptions options_;
  GroupSpec group_;
  std::vector<EquivariantStage> stages_;
};
TORCH_MODULE(EquivariantPolicy);

}  // namespace seil::nn
