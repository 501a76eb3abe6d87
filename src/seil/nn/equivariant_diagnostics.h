#pragma once
// What an equivariant policy's trunk and head are doing on a batch, for finding why a run
// stops learning the planar move (docs/method.md, "Why some seeds did not learn").
//
// The (dx, dy) output is an equivariant map into the standard representation, so by Schur's
// lemma it sees only the standard-isotypic part of the final regular fields: a trunk whose
// final features are the same for every group element (or whose non-trivial part lies in
// other irreps) gives a zero vector output whatever the head's weights.
#include <torch/torch.h>

#include <array>
#include <vector>

#include "seil/nn/d4_layers.h"
#include "seil/nn/equivariant_policy.h"

namespace seil::nn {

// Energy of regular fields (B x fields*|G|, or B x fields*|G| x H x W, channels at each pixel)
// split by isotypic part of the regular representation, summed over the batch and fields.
struct IsotypicEnergy {
  double total = 0;
  double orientation = 0;  // what is left after the mean over each field's |G| channels
  double standard = 0;     // the 2-d rotation/reflection representation: what (dx, dy) reads
  double orientation_share() const { return total > 0 ? orientation / total : 0.0; }
  double standard_share() const { return total > 0 ? standard / total : 0.0; }
};
IsotypicEnergy isotypic_energy(const GroupSpec& group, const torch::Tensor& fields);
// The standard-isotypic part itself: P v[(j, k)] = (v[(j, k)] - v[(j, k + 2)]) / 2, the
// projection (2 / |G|) sum_g chi(g) rho(g) for D4 and C4 alike (chi = 2, 0, -2, 0 on r^k and
// 0 on reflections).
torch::Tensor standard_part(const GroupSpec& group, const torch::Tensor& fields);
// The asymmetric share of StageActivity for regular fields B x F*|G| x H x W.
double asymmetric_share(const GroupSpec& group, const torch::Tensor& fields);

struct StageActivity {
  double dead_channels = 0;  // share of channels that are 0 at every pixel of every sample
  double zero_share = 0;     // share of all activations that are 0 (the ReLU's off side)
  IsotypicEnergy energy;     // per pixel, over each field's |G| channels
  // Share of the map's energy outside its group average (1/|G|) sum_g g . x under the joint
  // spatial and channel action: what of the map an invariant summary could not keep. At the
  // last, 1 x 1 stage it equals the features' orientation share.
  double asymmetric_share = 0;
};

struct EquivariantDiagnostics {
  std::vector<StageActivity> stages;  // every stage, after its ReLU
  IsotypicEnergy features;            // the final 1 x 1 regular fields the head reads
  double feature_rms = 0;
  std::array<double, 5> loss_per_dim{};  // MSE of [p_open, dx, dy, dz, dyaw] against the labels
};

// One forward of `net` on `images` (no gradient), in the caller's precision scope. `regressed`
// maps the head's output z to what the loss compares with the labels (z, or tanh z).
EquivariantDiagnostics diagnose(EquivariantPolicyImpl& net, const torch::Tensor& images, const torch::Tensor& actions,
                                const std::function<torch::Tensor(const torch::Tensor&)>& regressed);

// Norms of the gradients the last backward left on the head's weights: the vector (dx, dy)
// weights against the scalar ones (rows p_open, dz, dyaw).
struct HeadGradients {
  double vector = 0;
  std::array<double, 3> scalar{};
};
HeadGradients head_gradients(ActionHeadImpl& head);

}  // namespace seil::nn
