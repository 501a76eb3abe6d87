#include "seil/nn/equivariant_policy.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace seil::nn {
namespace {

namespace F = torch::nn::functional;

[[noreturn]] void bad_layout(const EquivariantPolicyOptions& o, const std::string& why) {
  std::ostringstream msg;
  msg << "EquivariantPolicy: input_size " << o.input_size << " with first_pool=" << (o.first_pool ? "true" : "false")
      << " and n_hidden " << o.n_hidden << ": " << why
      << " (the layout needs 8x8 after the four pooled stages: input_size 128 with first_pool, 64 without)";
  throw std::invalid_argument(msg.str());
}

}  // namespace

std::vector<EquivariantStage> equivariant_layout(const EquivariantPolicyOptions& o) {
  if (o.n_hidden <= 0 || o.n_hidden % 8 != 0) bad_layout(o, "n_hidden must be a positive multiple of 8");
  if (o.in_channels <= 0) bad_layout(o, "in_channels must be positive");
  if (o.input_size <= 0) bad_layout(o, "input_size must be positive");
  const int64_t n = o.n_hidden;
  // {fields, padding, pool} of the reference layout.
  const std::vector<EquivariantStage> plan = {
      {n / 8, 1, o.first_pool, 0, 0}, {n / 4, 1, true, 0, 0}, {n / 2, 1, true, 0, 0}, {n, 1, true, 0, 0},
      {2 * n, 1, false, 0, 0},        {n, 0, true, 0, 0},     {n, 0, false, 0, 0},
  };
  std::vector<EquivariantStage> stages;
  int64_t size = o.input_size;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    EquivariantStage s = plan[i];
    s.in_size = size;
    size += 2 * s.padding - 2;  // 3x3 conv, stride 1
    if (size < 1) bad_layout(o, "stage " + std::to_string(i + 1) + " has no output pixels left");
    if (s.pool) {
      // An odd side would drop a border row/column asymmetrically and break exact equivariance.
      if (size % 2 != 0)
        bad_layout(o, "stage " + std::to_string(i + 1) + " pools an odd " + std::to_string(size) + "x" +
                          std::to_string(size) + " map");
      size /= 2;
    }
    s.out_size = size;
    stages.push_back(s);
  }
  if (size != 1)
    bad_layout(o, "the last stage ends at " + std::to_string(size) + "x" + std::to_string(size) + ", not 1x1");
  return stages;
}

EquivariantPolicyImpl::EquivariantPolicyImpl(const EquivariantPolicyOptions& options)
    : options_(options), group_(options.dihedral), stages_(equivariant_layout(options)) {
  const bool d = options.dihedral;
  lift = register_module(
      "conv1",
      LiftingConv(
          LiftingConvOptions(options.in_channels, stages_[0].out_fields).padding(stages_[0].padding).dihedral(d)));
  for (std::size_t i = 1; i < stages_.size(); ++i) {
    const auto opts =
        GroupConvOptions(stages_[i - 1].out_fields, stages_[i].out_fields).padding(stages_[i].padding).dihedral(d);
    convs.push_back(register_module("conv" + std::to_string(i + 1), GroupConv(opts)));
  }
  if (options.field_norm) {
    for (std::size_t i = 0; i < stages_.size(); ++i)
      norms.push_back(register_module("norm" + std::to_string(i + 1), FieldBatchNorm(stages_[i].out_fields, d)));
  }
  head = register_module("head", ActionHead(ActionHeadOptions(stages_.back().out_fields).dihedral(d)));
}

torch::Tensor EquivariantPolicyImpl::features(const torch::Tensor& x, const StageObserver& each_stage) {
  const int64_t s = options_.input_size;
  TORCH_CHECK(x.dim() == 4 && x.size(1) == options_.in_channels && x.size(2) == s && x.size(3) == s,
              "EquivariantPolicy expects B x ", options_.in_channels, " x ", s, " x ", s, " input, got ", x.sizes());
  torch::Tensor h = x;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    h = i == 0 ? lift->forward(h) : convs[i - 1]->forward(h);
    if (!norms.empty()) h = norms[i]->forward(h);
    h.relu_();  // the conv (or norm) output is not needed by its backward
    if (each_stage) each_stage(i, h);
    if (stages_[i].pool) h = F::max_pool2d(h, F::MaxPool2dFuncOptions(2));
  }
  return h;
}

torch::Tensor EquivariantPolicyImpl::head_output(const torch::Tensor& x) { return head->forward(features(x)); }

torch::Tensor EquivariantPolicyImpl::forward(const torch::Tensor& x) { return torch::tanh(head_output(x)); }

}  // namespace seil::nn
