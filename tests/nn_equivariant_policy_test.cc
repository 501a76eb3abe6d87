// The SEIL equivariant policy: layout, exact D4 / C4 equivariance of the action, eval cache,
// serialization and a small learning sanity check.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "seil/core/d4.h"
#include "seil/nn/equivariant_policy.h"
#include "seil/nn/policy.h"

namespace seil::nn {
namespace {

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  return (a.to(torch::kFloat64) - b.to(torch::kFloat64)).abs().max().item<double>();
}

// Non-zero biases (a wrongly shared bias would break equivariance) and a head at full scale, so
// that the actions are O(0.1 - 1) against the tolerances (the init keeps them small).
void randomize(EquivariantPolicy& policy) {
  torch::NoGradGuard no_grad;
  for (auto& p : policy->named_parameters())
    if (p.key().find("bias") != std::string::npos) p.value().normal_(0.0, 0.1);
  policy->head->scalar_weight.mul_(10.0);
  policy->head->vector_weight.mul_(10.0);
}

int64_t parameter_count(torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

// g . image through seil::D4Element::apply_image on every channel of every batch item: the
// same image action the projection tests use.
torch::Tensor apply_image(const D4Element& g, const torch::Tensor& images) {
  const torch::Tensor src = images.to(torch::kFloat64).contiguous();
  const int64_t n = src.size(-1);
  torch::Tensor out = torch::empty_like(src);
  const int64_t planes = src.numel() / (n * n);
  for (int64_t i = 0; i < planes; ++i) {
    const double* p = src.data_ptr<double>() + i * n * n;
    const std::vector<double> moved = g.apply_image(std::vector<double>(p, p + n * n), static_cast<int>(n));
    std::copy(moved.begin(), moved.end(), out.data_ptr<double>() + i * n * n);
  }
  return out.to(images.scalar_type());
}

// The action g . a: (dx, dy) -> g.apply(dx, dy), dyaw -> sign(g) dyaw (D4 only).
torch::Tensor transform_action(const D4Element& g, const torch::Tensor& a, bool dihedral) {
  const torch::Tensor src = a.to(torch::kFloat64).contiguous();
  torch::Tensor out = src.clone();
  for (int64_t b = 0; b < src.size(0); ++b) {
    const auto [dx, dy] = g.apply(src[b][1].item<double>(), src[b][2].item<double>());
    out[b][1] = dx;
    out[b][2] = dy;
    if (dihedral) out[b][4] = g.yaw_sign() * src[b][4].item<double>();
  }
  return out.to(a.scalar_type());
}

// Checks policy(g . x) == g . policy(x) for every element and that the check is not vacuous.
void expect_equivariant(EquivariantPolicy& policy, const torch::Tensor& x, double tol, double min_moved = 0.01) {
  const bool d = policy->options().dihedral;
  const torch::Tensor a = policy->forward(x);
  ASSERT_EQ(a.sizes(), (std::vector<int64_t>{x.size(0), 5}));
  EXPECT_GT(a.abs().max().item<double>(), 0.05) << "outputs are all ~0";
  EXPECT_LE(a.abs().max().item<double>(), 1.0);
  double moved = 0.0, worst = 0.0;
  for (const D4Element& g : d ? D4Element::all() : GroupSpec::cyclic4().elements()) {
    const torch::Tensor expected = transform_action(g, a, d);
    const double err = max_abs_diff(policy->forward(apply_image(g, x)), expected);
    EXPECT_LT(err, tol) << "rotations " << g.rotations << " reflect " << g.reflect;
    worst = std::max(worst, err);
    moved = std::max(moved, max_abs_diff(expected.narrow(1, 1, 2), a.narrow(1, 1, 2)));
  }
  EXPECT_GT(moved, min_moved) << "(dx, dy) does not change under the group: the test would be vacuous";
  EXPECT_GT(moved, 100 * worst);
}

// ---------------------------------------------------------------------------------------------
// Layout

TEST(EquivariantLayoutTest, ReferenceSizes) {
  const auto stages = equivariant_layout({});
  ASSERT_EQ(stages.size(), 7u);
  const std::vector<int64_t> fields = {8, 16, 32, 64, 128, 64, 64};
  const std::vector<int64_t> out_sizes = {64, 32, 16, 8, 8, 3, 1};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(stages[i].out_fields, fields[i]);
    EXPECT_EQ(stages[i].out_size, out_sizes[i]);
  }
  EquivariantPolicyOptions small;
  small.input_size = 64;
  small.n_hidden = 32;
  small.first_pool = false;
  const auto s64 = equivariant_layout(small);
  EXPECT_EQ(s64[0].out_size, 64);
  EXPECT_EQ(s64[1].out_size, 32);
  EXPECT_EQ(s64[3].out_size, 8);
  EXPECT_EQ(s64.back().out_size, 1);
  EXPECT_EQ(s64[0].out_fields, 4);
}

TEST(EquivariantLayoutTest, RejectsLayoutsThatMissOneByOne) {
  auto expect_invalid = [](EquivariantPolicyOptions o) {
    EXPECT_THROW(EquivariantPolicy{o}, std::invalid_argument);
    try {
      equivariant_layout(o);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("EquivariantPolicy"), std::string::npos);
    }
  };
  EquivariantPolicyOptions o;
  o.input_size = 32;
  expect_invalid(o);  // 32 -> 2x2 after the pooled stages
  o.first_pool = false;
  expect_invalid(o);  // 32 -> 4x4
  o.input_size = 64;
  o.first_pool = true;
  expect_invalid(o);
  o.input_size = 128;
  o.first_pool = false;
  expect_invalid(o);
  o = {};
  o.input_size = 130;  // 130 -> 65 -> odd pool
  expect_invalid(o);
  o = {};
  o.n_hidden = 12;
  expect_invalid(o);
  o = {};
  o.in_channels = 0;
  expect_invalid(o);
}

TEST(EquivariantPolicyTest, ReferenceParameterCounts) {
  // Free group-conv weights: out_fields * in_fields * |G| * 9, plus one bias per output field.
  auto expected = [](int64_t n_g) {
    const std::vector<int64_t> f = {8, 16, 32, 64, 128, 64, 64};
    int64_t total = f[0] * 2 * 9 + f[0];
    for (std::size_t i = 1; i < f.size(); ++i) total += f[i] * f[i - 1] * n_g * 9 + f[i];
    return total + 3 * 64 + 2 * 64 + (n_g == 8 ? 2 : 3);  // head
  };
  EquivariantPolicy d4;
  EquivariantPolicyOptions o;
  o.dihedral = false;
  EquivariantPolicy c4(o);
  EXPECT_EQ(parameter_count(*d4), expected(8));
  EXPECT_EQ(parameter_count(*c4), expected(4));
  EXPECT_EQ(parameter_count(*d4), 1668938);
  EXPECT_EQ(parameter_count(*c4), 834891);
}

// ---------------------------------------------------------------------------------------------
// Equivariance of the whole policy

EquivariantPolicyOptions small_options(int input_size, bool dihedral) {
  EquivariantPolicyOptions o;
  o.input_size = input_size;
  o.n_hidden = 8;
  o.dihedral = dihedral;
  o.first_pool = input_size == 128;
  return o;
}

TEST(EquivariantPolicyTest, D4EquivariantDouble64) {
  torch::manual_seed(1);
  EquivariantPolicy policy(small_options(64, true));
  randomize(policy);
  policy->to(torch::kFloat64);
  expect_equivariant(policy, torch::randn({3, 2, 64, 64}, torch::kFloat64), 1e-10);
}

TEST(EquivariantPolicyTest, D4EquivariantFloat32RealisticInput) {
  torch::manual_seed(2);
  EquivariantPolicy policy(small_options(64, true));
  randomize(policy);
  // A realistic input: channel 0 a depth image (table 0.15 m below, an off-centre block 5 cm
  // below the fingertips, a little noise), channel 1 the constant holding flag.
  torch::Tensor x = torch::full({2, 2, 64, 64}, 0.15) + torch::rand({2, 2, 64, 64}) * 0.01;
  x[0][0].slice(0, 10, 26).slice(1, 35, 51).fill_(0.05);
  x[1][0].slice(0, 40, 52).slice(1, 5, 30).fill_(0.05);
  x.select(1, 1)[0].fill_(1.0);
  x.select(1, 1)[1].fill_(0.0);
  // Small depths give small (dx, dy) at init; 1e-3 is still far above the float32 error (~1e-7).
  expect_equivariant(policy, x, 1e-4, 1e-3);
}

TEST(EquivariantPolicyTest, D4EquivariantDefaultSize128) {
  torch::manual_seed(3);
  EquivariantPolicy policy(small_options(128, true));
  randomize(policy);
  policy->to(torch::kFloat64);
  expect_equivariant(policy, torch::randn({2, 2, 128, 128}, torch::kFloat64), 1e-10);
  policy->to(torch::kFloat32);
  expect_equivariant(policy, torch::randn({2, 2, 128, 128}), 1e-4);
}

TEST(EquivariantPolicyTest, C4EquivariantAndNotReflectionEquivariant) {
  torch::manual_seed(4);
  EquivariantPolicy policy(small_options(64, false));
  randomize(policy);
  policy->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({3, 2, 64, 64}, torch::kFloat64);
  expect_equivariant(policy, x, 1e-10);
  // Reflections are not in C4: the D4 check must fail there (so it can detect errors at all).
  const D4Element flip{0, true};
  EXPECT_GT(max_abs_diff(policy->forward(apply_image(flip, x)), transform_action(flip, policy->forward(x), true)),
            1e-3);
}

TEST(EquivariantPolicyTest, EvalModeIsEquivariantToo) {
  torch::manual_seed(5);
  EquivariantPolicy policy(small_options(64, true));
  randomize(policy);
  policy->eval();
  torch::NoGradGuard no_grad;
  expect_equivariant(policy, torch::randn({1, 2, 64, 64}), 1e-4);
}

TEST(EquivariantPolicyTest, FieldNormsKeepItExactlyEquivariantInTrainAndEvalMode) {
  for (bool dihedral : {true, false}) {
    torch::manual_seed(6);
    EquivariantPolicyOptions o = small_options(64, dihedral);
    o.field_norm = true;
    EquivariantPolicy policy(o);
    randomize(policy);
    policy->to(torch::kFloat64);
    EXPECT_EQ(policy->norms.size(), 7u);
    // Train mode: the statistics of the whole batch, which the group permutes.
    const torch::Tensor x = torch::randn({3, 2, 64, 64}, torch::kFloat64) + 0.2;
    expect_equivariant(policy, x, 1e-10);
    policy->eval();  // the running statistics those forwards gathered
    torch::NoGradGuard no_grad;
    expect_equivariant(policy, x.narrow(0, 0, 1), 1e-10);
  }
}

TEST(EquivariantPolicyTest, TheLinearHeadsActionIsD4EquivariantWithItsClip) {
  PolicyConfig c;
  c.input_size = 64;
  c.n_hidden = 8;
  c.first_pool = false;
  c.output = HeadOutput::kLinear;
  torch::manual_seed(1);
  auto policy = make_policy(c);
  {
    // A head at 30x its init: the raw outputs pass +-1, so the clip is part of what is checked.
    torch::NoGradGuard no_grad;
    for (auto& p : policy->named_parameters()) {
      if (p.key().find("bias") != std::string::npos) p.value().normal_(0.0, 0.1);
      if (p.key().find("head.") != std::string::npos && p.key().find("weight") != std::string::npos)
        p.value().mul_(30.0);
    }
  }
  policy->to(torch::kFloat64);
  const torch::Tensor x = torch::randn({3, 2, 64, 64}, torch::kFloat64);
  const torch::Tensor a = policy->act(x);
  ASSERT_EQ(a.sizes(), (std::vector<int64_t>{3, 5}));
  EXPECT_GT((a.abs() == 1.0).sum().item<int>(), 0) << "no output reached the clip";
  EXPECT_GT((a.abs() < 1.0).sum().item<int>(), 0) << "every output is clipped";
  double moved = 0.0;
  for (const D4Element& g : D4Element::all()) {
    const torch::Tensor expected = transform_action(g, a, true);
    EXPECT_LT(max_abs_diff(policy->act(apply_image(g, x)), expected), 1e-10)
        << "rotations " << g.rotations << " reflect " << g.reflect;
    moved = std::max(moved, max_abs_diff(expected, a));
  }
  EXPECT_GT(moved, 0.01);
}

// ---------------------------------------------------------------------------------------------
// Train / eval, cache refresh, serialization

TEST(EquivariantPolicyTest, EvalCacheMatchesTrainAndRefreshesAfterAStep) {
  torch::manual_seed(6);
  EquivariantPolicy policy(small_options(64, true));
  randomize(policy);
  const torch::Tensor x = torch::randn({4, 2, 64, 64});
  const torch::Tensor target = torch::rand({4, 5}) * 1.6 - 0.8;
  const torch::Tensor train_out = policy->forward(x);
  policy->eval();
  torch::Tensor eval_out;
  {
    torch::NoGradGuard no_grad;
    eval_out = policy->forward(x);
    EXPECT_EQ(max_abs_diff(policy->forward(x), train_out), 0.0);  // second call hits the cache
  }
  EXPECT_EQ(max_abs_diff(eval_out, train_out), 0.0);

  policy->train();
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(1e-2));
  adam.zero_grad();
  torch::mse_loss(policy->forward(x), target).backward();
  adam.step();
  const torch::Tensor stepped_train = policy->forward(x);
  policy->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor stepped_eval = policy->forward(x);
  EXPECT_EQ(max_abs_diff(stepped_eval, stepped_train), 0.0);
  EXPECT_GT(max_abs_diff(stepped_eval, eval_out), 1e-3);

  // An optimizer step taken while the module is in eval mode (no train() call in between, the
  // cache already filled) also refreshes the cache.
  {
    torch::AutoGradMode enable_grad(true);
    policy->train();
    adam.zero_grad();
    torch::mse_loss(policy->forward(x), target).backward();
    policy->eval();
  }
  const torch::Tensor before_step = policy->forward(x);
  EXPECT_EQ(max_abs_diff(before_step, stepped_eval), 0.0);
  adam.step();
  const torch::Tensor after_step = policy->forward(x);
  policy->train();
  EXPECT_EQ(max_abs_diff(after_step, policy->forward(x)), 0.0);
  EXPECT_GT(max_abs_diff(after_step, before_step), 1e-3);
  policy->eval();
  const torch::Tensor stepped_eval_2 = policy->forward(x);

  // So do in-place writes (soft updates, manual edits) under NoGradGuard.
  for (auto& p : policy->parameters()) p.mul_(1.01);
  const torch::Tensor scaled_eval = policy->forward(x);
  policy->train();
  EXPECT_EQ(max_abs_diff(scaled_eval, policy->forward(x)), 0.0);
  EXPECT_GT(max_abs_diff(scaled_eval, stepped_eval_2), 1e-4);
}

TEST(EquivariantPolicyTest, SaveLoadRoundTrip) {
  torch::manual_seed(7);
  EquivariantPolicy policy(small_options(64, true));
  randomize(policy);
  const torch::Tensor x = torch::randn({2, 2, 64, 64});
  const torch::Tensor out = policy->forward(x);
  std::stringstream stream;
  torch::save(policy, stream);

  torch::manual_seed(8);
  EquivariantPolicy fresh(small_options(64, true));
  fresh->eval();
  {
    torch::NoGradGuard no_grad;
    EXPECT_GT(max_abs_diff(fresh->forward(x), out), 1e-3);  // fills the eval cache with the old weights
  }
  torch::load(fresh, stream);
  torch::NoGradGuard no_grad;
  EXPECT_EQ(max_abs_diff(fresh->forward(x), out), 0.0);
  fresh->train();
  EXPECT_EQ(max_abs_diff(fresh->forward(x), out), 0.0);
  EXPECT_EQ(fresh->named_parameters().size(), policy->named_parameters().size());
}

TEST(EquivariantPolicyTest, ParametersAndBuffersFollowDtype) {
  EquivariantPolicy policy(small_options(64, true));
  policy->to(torch::kFloat64);
  for (const auto& p : policy->parameters()) EXPECT_EQ(p.scalar_type(), torch::kFloat64);
  const torch::Tensor a = policy->forward(torch::randn({1, 2, 64, 64}, torch::kFloat64));
  EXPECT_EQ(a.scalar_type(), torch::kFloat64);
  EXPECT_THROW(policy->forward(torch::randn({1, 2, 32, 32}, torch::kFloat64)), c10::Error);
}

// ---------------------------------------------------------------------------------------------
// Learning sanity: the smallest valid policy (n_hidden 8; input 64 without the first pool, since
// 32 does not reach 1x1 with this layout) memorizes a fixed batch.

TEST(EquivariantPolicyTest, FitsAFixedBatch) {
  torch::manual_seed(9);
  EquivariantPolicy policy(small_options(64, true));
  const torch::Tensor x = torch::randn({8, 2, 64, 64});
  const torch::Tensor target = torch::rand({8, 5}) * 1.6 - 0.8;
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(1e-3));
  double first = 0.0, last = 1.0;
  int steps = 0;
  for (; steps < 300 && last >= 0.02; ++steps) {
    adam.zero_grad();
    torch::Tensor loss = torch::mse_loss(policy->forward(x), target);
    loss.backward();
    adam.step();
    last = loss.item<double>();
    if (steps == 0) first = last;
  }
  EXPECT_LT(last, 0.02) << "after " << steps << " steps, initial loss " << first;
  EXPECT_LT(last, first);
  RecordProperty("steps", steps);
}

}  // namespace
}  // namespace seil::nn
