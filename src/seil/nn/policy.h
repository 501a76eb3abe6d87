#pragma once
// The policy interface every method trains and evaluates through: images in (B x 2 x H x W:
// depth, holding flag), normalised actions out (B x 5: p_open, dx, dy, dz, dyaw in [-1, 1]).
// Explicit policies (equivariant, CNN) regress the action with MSE; the implicit policy
// learns an energy with InfoNCE and acts by derivative-free optimisation.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "seil/core/enum_names.h"

namespace seil::nn {

class EquivariantPolicyImpl;

enum class Architecture { kEquivariant, kCnn, kImplicit };
const std::vector<EnumName<Architecture>>& enum_names(Architecture);

// Explicit policies: how the head's output z becomes the action. kTanh (the reference): MSE on
// tanh(z). kLinear: MSE on z itself, clipped to [-1, 1] only when acting. The gripper and
// the full-speed moves are labelled exactly +-1, the asymptote of tanh, so the tanh head
// pushes z without bound, and once a step throws a sample to the wrong side, MSE through the
// flat tanh has no gradient to bring it back (docs/results.md, "the training collapse").
enum class HeadOutput { kTanh, kLinear };
const std::vector<EnumName<HeadOutput>>& enum_names(HeadOutput);

struct PolicyConfig {
  Architecture architecture = Architecture::kEquivariant;
  int input_size = 128;
  int n_hidden = 64;        // width: the equivariant net's fields scale with it, the CNNs' channels too
  bool dihedral = true;     // D4 (true) or C4 (false), equivariant only
  bool first_pool = true;   // equivariant only: drop the first pool for 64 x 64 inputs
  bool field_norm = false;  // equivariant only: FieldBatchNorm before every ReLU (EquivariantPolicyOptions)
  HeadOutput output = HeadOutput::kTanh;  // explicit policies only
  // Implicit BC (the reference code's settings, docs/method.md).
  int ibc_negatives = 2048;  // uniform counter-examples per sample for InfoNCE
  int ibc_samples = 2048;    // derivative-free optimiser population
  int ibc_iterations = 3;
  double ibc_noise = 0.33;  // resampling noise, halved every iteration
  double ibc_bound = 1.1;   // samples live in [-bound, bound]^5
};

class PolicyImpl : public torch::nn::Module {
 public:
  // The action for each image, normalised to [-1, 1] (deterministic for explicit policies).
  virtual torch::Tensor act(const torch::Tensor& images) = 0;
  // The training loss on a batch of expert actions (B x 5).
  virtual torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& actions) = 0;
};

// Builds the policy of `config`; throws seil::Error on a shape the architecture cannot take.
std::shared_ptr<PolicyImpl> make_policy(const PolicyConfig& config);
// The equivariant network inside a policy make_policy built (nullptr for the other
// architectures): what the training diagnostics look into.
EquivariantPolicyImpl* equivariant_network(PolicyImpl& policy);
// What make_policy would refuse, without building anything: throws std::invalid_argument
// naming the field (a width or an input size the architecture's layout cannot take).
void check_policy_config(const PolicyConfig& config);

// The explicit policies' action from the head's output z, and their regression loss on it.
torch::Tensor action_from_head(const torch::Tensor& z, HeadOutput output);
// What the regression loss compares with the labels: z itself (kLinear) or tanh(z).
torch::Tensor regressed_output(const torch::Tensor& z, HeadOutput output);
torch::Tensor regression_loss(const torch::Tensor& z, const torch::Tensor& actions, HeadOutput output);

// SpatialSoftArgmax: per channel, the softmax-weighted mean (row, col) position in [-1, 1],
// interleaved (row_c, col_c): B x C x H x W -> B x 2C.
torch::Tensor spatial_soft_argmax(const torch::Tensor& features);

}  // namespace seil::nn
