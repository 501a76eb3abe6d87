#include "seil/nn/policy.h"

#include "seil/core/error.h"
#include "seil/nn/cnn_policy.h"
#include "seil/nn/equivariant_policy.h"
#include "seil/nn/implicit_policy.h"

namespace seil::nn {

torch::Tensor spatial_soft_argmax(const torch::Tensor& features) {
  const int64_t b = features.size(0), c = features.size(1), h = features.size(2), w = features.size(3);
  const torch::Tensor weights = torch::softmax(features.reshape({b, c, h * w}), -1).reshape({b, c, h, w});
  const torch::Tensor rows = torch::linspace(-1.0, 1.0, h, features.options());
  const torch::Tensor cols = torch::linspace(-1.0, 1.0, w, features.options());
  const torch::Tensor row = (weights.sum(3) * rows).sum(2);  // B x C
  const torch::Tensor col = (weights.sum(2) * cols).sum(2);
  return torch::stack({row, col}, 2).reshape({b, 2 * c});
}

const std::vector<EnumName<Architecture>>& enum_names(Architecture) {
  static const std::vector<EnumName<Architecture>> names = {
      {Architecture::kEquivariant, "equivariant"}, {Architecture::kCnn, "cnn"}, {Architecture::kImplicit, "implicit"}};
  return names;
}

const std::vector<EnumName<HeadOutput>>& enum_names(HeadOutput) {
  static const std::vector<EnumName<HeadOutput>> names = {{HeadOutput::kTanh, "tanh"}, {HeadOutput::kLinear, "linear"}};
  return names;
}

torch::Tensor action_from_head(const torch::Tensor& z, HeadOutput output) {
  return output == HeadOutput::kLinear ? z.clamp(-1.0, 1.0) : torch::tanh(z);
}

torch::Tensor regressed_output(const torch::Tensor& z, HeadOutput output) {
  return output == HeadOutput::kLinear ? z : torch::tanh(z);
}

torch::Tensor regression_loss(const torch::Tensor& z, const torch::Tensor& actions, HeadOutput output) {
  return torch::mse_loss(regressed_output(z, output), actions);
}

namespace {

// The equivariant network as a policy, regressing the action with MSE. tanh and the clip are
// odd and elementwise, so they commute with D4's permutations and sign flips of the outputs.
class EquivariantMsePolicy : public PolicyImpl {
 public:
  explicit EquivariantMsePolicy(const PolicyConfig& c) : output_(c.output) {
    EquivariantPolicyOptions o;
    o.input_size = c.input_size;
    o.n_hidden = c.n_hidden;
    o.dihedral = c.dihedral;
    o.first_pool = c.first_pool;
    o.field_norm = c.field_norm;
    net_ = register_module("net", EquivariantPolicy(o));
  }
  torch::Tensor act(const torch::Tensor& images) override {
    return action_from_head(net_->head_output(images), output_);
  }
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& actions) override {
    return regression_loss(net_->head_output(images), actions, output_);
  }
  EquivariantPolicyImpl* net() { return net_.get(); }

 private:
  HeadOutput output_;
  EquivariantPolicy net_{nullptr};
};

}  // namespace

void check_policy_config(const PolicyConfig& c) {
  if (c.n_hidden < 1)
    throw std::invalid_argument("field 'policy/n_hidden': must be at least 1, got " + std::to_string(c.n_hidden));
  if (c.field_norm && c.architecture != Architecture::kEquivariant) {
    throw std::invalid_argument("field 'policy/field_norm': only the equivariant architecture has field norms, not '" +
                                std::string(name_of(c.architecture)) + "'");
  }
  if (c.architecture == Architecture::kEquivariant) {
    EquivariantPolicyOptions o;
    o.input_size = c.input_size;
    o.n_hidden = c.n_hidden;
    o.dihedral = c.dihedral;
    o.first_pool = c.first_pool;
    try {
      equivariant_layout(o);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("fields 'policy/input_size', 'policy/first_pool', 'policy/n_hidden': ") +
                                  e.what());
    }
  }
  if (c.architecture == Architecture::kImplicit && (c.ibc_negatives < 1 || c.ibc_samples < 1 || c.ibc_iterations < 1)) {
    throw std::invalid_argument(
        "fields 'policy/ibc_negatives', 'policy/ibc_samples', 'policy/ibc_iterations': "
        "must be at least 1, got " +
        std::to_string(c.ibc_negatives) + ", " + std::to_string(c.ibc_samples) + ", " +
        std::to_string(c.ibc_iterations));
  }
}

EquivariantPolicyImpl* equivariant_network(PolicyImpl& policy) {
  auto* equivariant = dynamic_cast<EquivariantMsePolicy*>(&policy);
  return equivariant ? equivariant->net() : nullptr;
}

std::shared_ptr<PolicyImpl> make_policy(const PolicyConfig& config) {
  try {
    switch (config.architecture) {
      case Architecture::kEquivariant:
        return std::make_shared<EquivariantMsePolicy>(config);
      case Architecture::kCnn:
        return std::make_shared<CnnPolicyImpl>(config);
      case Architecture::kImplicit:
        return std::make_shared<ImplicitPolicyImpl>(config);
    }
  } catch (const std::invalid_argument& e) {
    throw Error("policy '" + std::string(name_of(config.architecture)) + "': " + e.what());
  }
  throw Error("policy architecture out of range");
}

}  // namespace seil::nn
