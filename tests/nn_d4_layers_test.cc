// Exactness tests of the C4 / D4 group description and the equivariant layers.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "seil/core/d4.h"
#include "seil/nn/d4_layers.h"

namespace seil::nn {
namespace {

namespace F = torch::nn::functional;

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  return (a.to(torch::kFloat64) - b.to(torch::kFloat64)).abs().max().item<double>();
}

// Random non-zero biases so that a wrongly shared bias would break equivariance.
void randomize_biases(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  for (auto& p : m.named_parameters())
    if (p.key().find("bias") != std::string::npos) p.value().normal_(0.0, 0.3);
}

struct Case {
  bool dihedral;
  torch::Dtype dtype;
  double tol;
};

std::string case_label(const Case& c) {
  return std::string(c.dihedral ? "D4" : "C4") + (c.dtype == torch::kFloat64 ? "_f64" : "_f32");
}
std::string case_name(const testing::TestParamInfo<Case>& info) { return case_label(info.param); }
void PrintTo(const Case& c, std::ostream* os) { *os << case_label(c); }

class LayerEquivariance : public testing::TestWithParam<Case> {
 protected:
  void SetUp() override { torch::manual_seed(7); }
  GroupSpec group() const { return GroupSpec(GetParam().dihedral); }
  torch::Tensor randn(std::vector<int64_t> shape) const { return torch::randn(shape, torch::dtype(GetParam().dtype)); }
  template <typename M>
  void prepare(M& module) {
    randomize_biases(*module);
    module->to(GetParam().dtype);
  }
};

// ---------------------------------------------------------------------------------------------
// GroupSpec

TEST(GroupSpecTest, GroupAxioms) {
  for (bool d : {false, true}) {
    const GroupSpec g(d);
    ASSERT_EQ(g.order(), d ? 8 : 4);
    for (int a = 0; a < g.order(); ++a) {
      EXPECT_EQ(g.multiply(0, a), a);
      EXPECT_EQ(g.multiply(a, 0), a);
      EXPECT_EQ(g.multiply(a, g.inverse(a)), 0);
      EXPECT_EQ(g.multiply(g.inverse(a), a), 0);
      for (int b = 0; b < g.order(); ++b)
        for (int c = 0; c < g.order(); ++c) EXPECT_EQ(g.multiply(g.multiply(a, b), c), g.multiply(a, g.multiply(b, c)));
    }
  }
}

TEST(GroupSpecTest, ElementsMatchCoreD4) {
  const GroupSpec g = GroupSpec::dihedral4();
  const std::vector<D4Element> all = D4Element::all();
  const std::vector<D4Element> mine = g.elements();
  ASSERT_EQ(mine.size(), all.size());
  for (int e = 0; e < 8; ++e) {
    EXPECT_EQ(mine[e].rotations, all[e].rotations);
    EXPECT_EQ(mine[e].reflect, all[e].reflect);
    EXPECT_EQ(mine[e].rotations, g.rotations(e));
    EXPECT_EQ(mine[e].reflect, g.reflect(e) == 1);
    EXPECT_EQ(GroupSpec::index(g.reflect(e), g.rotations(e)), e);
  }
  EXPECT_EQ(GroupSpec::cyclic4().elements().size(), 4u);
}

TEST(GroupSpecTest, ImageActionMatchesApplyImageAndIsAHomomorphism) {
  const GroupSpec g = GroupSpec::dihedral4();
  for (int n : {3, 4, 5}) {
    const torch::Tensor x = torch::randn({2, n, n}, torch::kFloat64);
    for (int a = 0; a < 8; ++a) {
      // transform_trivial == rot90(flipLR^j(x), k) == D4Element::apply_image.
      for (int b = 0; b < 2; ++b) {
        const torch::Tensor plane = x[b].contiguous();
        std::vector<double> v(plane.data_ptr<double>(), plane.data_ptr<double>() + n * n);
        const std::vector<double> moved = g.element(a).apply_image(v, n);
        const torch::Tensor expected = torch::tensor(moved, torch::kFloat64).view({n, n});
        EXPECT_EQ(max_abs_diff(transform_trivial(g, a, x)[b], expected), 0.0);
      }
      // image_permutation is the same action as a gather.
      const std::vector<int64_t> perm = g.image_permutation(a, n);
      const torch::Tensor gathered =
          x.view({2, n * n}).index_select(1, torch::tensor(perm, torch::kLong)).view({2, n, n});
      EXPECT_EQ(max_abs_diff(gathered, transform_trivial(g, a, x)), 0.0);
      for (int b = 0; b < 8; ++b) {
        EXPECT_EQ(max_abs_diff(transform_trivial(g, a, transform_trivial(g, b, x)),
                               transform_trivial(g, g.multiply(a, b), x)),
                  0.0)
            << a << " " << b;
      }
    }
  }
}

TEST(GroupSpecTest, RepresentationsAreHomomorphisms) {
  for (bool d : {false, true}) {
    const GroupSpec g(d);
    for (int a = 0; a < g.order(); ++a) {
      // The vector rep is D4Element::apply on (d_row, d_col).
      const auto m = g.vector_matrix(a);
      for (auto [x, y] : {std::pair{1.0, 0.0}, std::pair{0.0, 1.0}, std::pair{0.3, -0.7}}) {
        const auto [ex, ey] = g.element(a).apply(x, y);
        EXPECT_DOUBLE_EQ(m[0] * x + m[1] * y, ex);
        EXPECT_DOUBLE_EQ(m[2] * x + m[3] * y, ey);
      }
      EXPECT_EQ(m[0] * m[3] - m[1] * m[2], g.sign(a));  // sign = det
      EXPECT_DOUBLE_EQ(g.sign(a), g.element(a).yaw_sign());
      for (int b = 0; b < g.order(); ++b) {
        const torch::Tensor ra = g.regular_matrix(a), rb = g.regular_matrix(b);
        EXPECT_EQ(max_abs_diff(ra.matmul(rb), g.regular_matrix(g.multiply(a, b))), 0.0);
        const auto mb = g.vector_matrix(b), mab = g.vector_matrix(g.multiply(a, b));
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) EXPECT_EQ(m[i * 2] * mb[j] + m[i * 2 + 1] * mb[2 + j], mab[i * 2 + j]);
        EXPECT_EQ(g.sign(a) * g.sign(b), g.sign(g.multiply(a, b)));
      }
      // transform_regular on B x F*|G| applies rho_reg(a) to every field.
      const torch::Tensor v = torch::randn({3, 2 * g.order()}, torch::kFloat64);
      const torch::Tensor expected = v.view({3, 2, g.order()}).matmul(g.regular_matrix(a).t()).view({3, -1});
      EXPECT_EQ(max_abs_diff(transform_regular(g, a, v), expected), 0.0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Dense filter structure and the custom backward

// K[o, h, c] = act_h(W[o, c]) built with differentiable torch ops (the spec's formula).
torch::Tensor reference_lifting_filter(const GroupSpec& g, const torch::Tensor& w) {
  std::vector<torch::Tensor> blocks;
  for (int h = 0; h < g.order(); ++h) blocks.push_back(transform_trivial(g, h, w));
  const auto s = w.sizes();
  return torch::stack(blocks, 1).reshape({s[0] * g.order(), s[1], s[2], s[3]});
}

// K[o, h, c, h'] = act_h(W[o, c, h^-1 h']).
torch::Tensor reference_group_filter(const GroupSpec& g, const torch::Tensor& w) {
  std::vector<torch::Tensor> blocks;
  for (int h = 0; h < g.order(); ++h) {
    const torch::Tensor idx = torch::tensor(g.regular_permutation(h), torch::kLong);  // h' -> h^-1 h'
    blocks.push_back(transform_trivial(g, h, w.index_select(2, idx)));
  }
  const auto s = w.sizes();
  return torch::stack(blocks, 1).reshape({s[0] * g.order(), s[1] * g.order(), s[3], s[4]});
}

TEST(GatheredFilterTest, MatchesTheSpecFormulaAndItsGradient) {
  torch::manual_seed(3);
  for (bool d : {false, true}) {
    const GroupSpec g(d);
    for (int k : {1, 3, 5}) {
      LiftingConv lift(LiftingConvOptions(3, 4).kernel_size(k).padding(k / 2).dihedral(d));
      GroupConv conv(GroupConvOptions(4, 5).kernel_size(k).padding(k / 2).dihedral(d));
      lift->to(torch::kFloat64);
      conv->to(torch::kFloat64);
      randomize_biases(*lift);
      randomize_biases(*conv);
      EXPECT_EQ(max_abs_diff(lift->dense_filter(), reference_lifting_filter(g, lift->weight)), 0.0);
      EXPECT_EQ(max_abs_diff(conv->dense_filter(), reference_group_filter(g, conv->weight)), 0.0);

      // Gradients through the gathered filters equal autograd's through the reference formula.
      const torch::Tensor x = torch::randn({2, 3, 8, 8}, torch::kFloat64);
      const torch::Tensor probe = torch::randn({2, 5 * g.order(), 8, 8}, torch::kFloat64);
      const torch::Tensor out = conv->forward(torch::relu(lift->forward(x)));
      auto grads = torch::autograd::grad({(out * probe).sum()}, {lift->weight, conv->weight, lift->bias, conv->bias});
      auto ref_hidden = torch::relu(F::conv2d(x, reference_lifting_filter(g, lift->weight),
                                              F::Conv2dFuncOptions().bias(lift->dense_bias()).padding(k / 2)));
      auto ref_out = F::conv2d(ref_hidden, reference_group_filter(g, conv->weight),
                               F::Conv2dFuncOptions().bias(conv->dense_bias()).padding(k / 2));
      EXPECT_LT(max_abs_diff(out, ref_out), 1e-12);
      auto ref_grads =
          torch::autograd::grad({(ref_out * probe).sum()}, {lift->weight, conv->weight, lift->bias, conv->bias});
      for (std::size_t i = 0; i < grads.size(); ++i) EXPECT_LT(max_abs_diff(grads[i], ref_grads[i]), 1e-10) << i;
    }
  }
}

TEST(GatheredFilterTest, ParameterCountsAndBuffers) {
  LiftingConv lift(LiftingConvOptions(2, 8));
  GroupConv conv(GroupConvOptions(8, 16));
  GroupConv c4(GroupConvOptions(8, 16).dihedral(false));
  EXPECT_EQ(lift->weight.numel(), 8 * 2 * 9);
  EXPECT_EQ(lift->bias.numel(), 8);
  EXPECT_EQ(conv->weight.numel(), 16 * 8 * 8 * 9);
  EXPECT_EQ(conv->bias.numel(), 16);
  EXPECT_EQ(c4->weight.numel(), 16 * 8 * 4 * 9);
  EXPECT_EQ(lift->dense_filter().sizes(), (std::vector<int64_t>{64, 2, 3, 3}));
  EXPECT_EQ(conv->dense_filter().sizes(), (std::vector<int64_t>{128, 64, 3, 3}));
  EXPECT_EQ(c4->dense_filter().sizes(), (std::vector<int64_t>{64, 32, 3, 3}));
  // The gather indices stay integer when the module changes dtype.
  conv->to(torch::kFloat64);
  for (const auto& b : conv->buffers()) EXPECT_EQ(b.scalar_type(), torch::kLong);
  EXPECT_EQ(conv->weight.scalar_type(), torch::kFloat64);
  EXPECT_EQ(conv->dense_filter().scalar_type(), torch::kFloat64);
  EXPECT_NO_THROW(conv->forward(torch::randn({1, 64, 6, 6}, torch::kFloat64)));
  GroupConv no_bias(GroupConvOptions(2, 3).bias(false));
  EXPECT_FALSE(no_bias->bias.defined());
  EXPECT_EQ(no_bias->parameters().size(), 1u);
}

TEST(GatheredFilterTest, RejectsBadOptions) {
  EXPECT_THROW(LiftingConv(LiftingConvOptions(2, 8).kernel_size(2)), std::invalid_argument);
  EXPECT_THROW(LiftingConv(LiftingConvOptions(0, 8)), std::invalid_argument);
  EXPECT_THROW(GroupConv(GroupConvOptions(8, 0)), std::invalid_argument);
  EXPECT_THROW(GroupConv(GroupConvOptions(8, 4).padding(-1)), std::invalid_argument);
  EXPECT_THROW(ActionHead(ActionHeadOptions(0)), std::invalid_argument);
  GroupConv conv(GroupConvOptions(2, 3));
  EXPECT_THROW(conv->forward(torch::randn({1, 15, 5, 5})), c10::Error);
}

TEST(GatheredFilterTest, EvalCacheEqualsTrainAndFollowsTheWeights) {
  torch::manual_seed(5);
  GroupConv conv(GroupConvOptions(3, 4));
  randomize_biases(*conv);
  const torch::Tensor x = torch::randn({2, 24, 10, 10});
  const torch::Tensor train_out = conv->forward(x);
  conv->eval();
  EXPECT_EQ(max_abs_diff(conv->forward(x), train_out), 0.0);
  EXPECT_EQ(max_abs_diff(conv->forward(x), train_out), 0.0);  // from the cache
  // In-place weight changes (optimizer steps, loads, soft updates) refresh the cache.
  {
    torch::NoGradGuard no_grad;
    conv->weight.mul_(0.5);
    conv->bias.add_(1.0);
  }
  const torch::Tensor eval_out = conv->forward(x);
  conv->train();
  const torch::Tensor fresh = conv->forward(x);
  EXPECT_EQ(max_abs_diff(eval_out, fresh), 0.0);
  EXPECT_GT(max_abs_diff(fresh, train_out), 0.1);
  // The eval filter is a constant (as in e2cnn): it carries no graph.
  conv->eval();
  EXPECT_FALSE(conv->dense_filter().requires_grad());
  conv->train();
  EXPECT_TRUE(conv->dense_filter().requires_grad());
}

// An unpadded layer called in turn on one image (plain filter, matrix product) and on a
// channels-last batch (channels-last filter, convolution) keeps both filters: neither is
// rebuilt while the weights stay the same, and a weight change refreshes both.
TEST(GatheredFilterTest, EvalCacheKeepsOneFilterPerMemoryFormat) {
  torch::manual_seed(6);
  GroupConv conv(GroupConvOptions(3, 4));
  conv->eval();
  const auto plain = torch::MemoryFormat::Contiguous, last = torch::MemoryFormat::ChannelsLast;
  // Held, so a rebuilt filter could not land at the same address.
  const torch::Tensor first_plain = conv->dense_filter(plain), first_last = conv->dense_filter(last);
  EXPECT_TRUE(first_last.is_contiguous(last));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(conv->dense_filter(plain).data_ptr(), first_plain.data_ptr());
    EXPECT_EQ(conv->dense_filter(last).data_ptr(), first_last.data_ptr());
  }
  EXPECT_TRUE(torch::equal(conv->dense_filter(plain), conv->dense_filter(last)));
  {
    torch::NoGradGuard no_grad;
    conv->weight.mul_(0.5);
  }
  const torch::Tensor changed_plain = conv->dense_filter(plain), changed_last = conv->dense_filter(last);
  EXPECT_TRUE(torch::equal(changed_plain, changed_last));
  conv->train();
  EXPECT_TRUE(torch::equal(changed_plain, conv->dense_filter(plain).detach()));
}

// Batch-1 unpadded layers run in eval mode as one matrix product over the image's patches:
// the same outputs as the convolution, for plain and channels-last inputs, any output size.
TEST(GatheredFilterTest, BatchOneUnpaddedEvalProductEqualsTheConvolution) {
  torch::manual_seed(6);
  for (const int64_t side : {3, 6, 9}) {
    GroupConv conv(GroupConvOptions(3, 4).padding(0));
    randomize_biases(*conv);
    conv->to(torch::kFloat64);
    const torch::Tensor x = torch::randn({1, 24, side, side}, torch::kFloat64);
    const torch::Tensor train_out = conv->forward(x);
    conv->eval();
    const torch::Tensor product = conv->forward(x);
    ASSERT_EQ(product.sizes(), train_out.sizes()) << side;
    EXPECT_LT(max_abs_diff(product, train_out), 1e-12) << side;
    const torch::Tensor cl = conv->forward(x.contiguous(torch::MemoryFormat::ChannelsLast));
    EXPECT_TRUE(cl.is_contiguous(torch::MemoryFormat::ChannelsLast) || side == 3) << side;
    EXPECT_LT(max_abs_diff(cl, train_out), 1e-12) << side;
  }
  LiftingConv lift(LiftingConvOptions(2, 3).padding(0));
  const torch::Tensor image = torch::randn({1, 2, 7, 7});
  const torch::Tensor train_out = lift->forward(image);
  lift->eval();
  EXPECT_LT(max_abs_diff(lift->forward(image), train_out), 1e-5);
}

// ---------------------------------------------------------------------------------------------
// Equivariance of every layer, for every group element

TEST_P(LayerEquivariance, LiftingConv) {
  const GroupSpec g = group();
  for (auto [k, p] : {std::pair{3, 1}, std::pair{3, 0}, std::pair{5, 2}, std::pair{1, 0}}) {
    LiftingConv layer(LiftingConvOptions(3, 4).kernel_size(k).padding(p).dihedral(g.dihedral()));
    prepare(layer);
    const torch::Tensor x = randn({2, 3, 16, 16});
    const torch::Tensor y = layer->forward(x);
    for (int e = 0; e < g.order(); ++e) {
      EXPECT_LT(max_abs_diff(layer->forward(transform_trivial(g, e, x)), transform_regular(g, e, y)), GetParam().tol)
          << "k " << k << " p " << p << " element " << e;
    }
  }
}

TEST_P(LayerEquivariance, GroupConv) {
  const GroupSpec g = group();
  for (auto [k, p] : {std::pair{3, 1}, std::pair{3, 0}, std::pair{5, 2}, std::pair{1, 0}}) {
    GroupConv layer(GroupConvOptions(3, 5).kernel_size(k).padding(p).dihedral(g.dihedral()));
    prepare(layer);
    const torch::Tensor x = randn({2, 3 * g.order(), 16, 16});
    const torch::Tensor y = layer->forward(x);
    for (int e = 0; e < g.order(); ++e) {
      EXPECT_LT(max_abs_diff(layer->forward(transform_regular(g, e, x)), transform_regular(g, e, y)), GetParam().tol)
          << "k " << k << " p " << p << " element " << e;
    }
  }
}

TEST_P(LayerEquivariance, PoolingAndReLU) {
  const GroupSpec g = group();
  GroupPool group_pool(g.dihedral());
  const torch::Tensor x = randn({2, 3 * g.order(), 16, 16});
  for (int e = 0; e < g.order(); ++e) {
    const torch::Tensor gx = transform_regular(g, e, x);
    EXPECT_EQ(max_abs_diff(group_pool->forward(gx), transform_trivial(g, e, group_pool->forward(x))), 0.0);
    EXPECT_EQ(max_abs_diff(F::max_pool2d(gx, F::MaxPool2dFuncOptions(2)),
                           transform_regular(g, e, F::max_pool2d(x, F::MaxPool2dFuncOptions(2)))),
              0.0);
    EXPECT_EQ(max_abs_diff(torch::relu(gx), transform_regular(g, e, torch::relu(x))), 0.0);
  }
  EXPECT_EQ(group_pool->forward(x).sizes(), (std::vector<int64_t>{2, 3, 16, 16}));
}

// Expected head output for g . features: (dx, dy) by the vector rep, dyaw by the sign rep (D4).
torch::Tensor transform_action(const GroupSpec& g, int e, const torch::Tensor& a) {
  torch::Tensor out = a.clone();
  const auto m = g.vector_matrix(e);
  out.select(1, 1).copy_(m[0] * a.select(1, 1) + m[1] * a.select(1, 2));
  out.select(1, 2).copy_(m[2] * a.select(1, 1) + m[3] * a.select(1, 2));
  if (g.dihedral()) out.select(1, 4).mul_(g.sign(e));
  return out;
}

TEST_P(LayerEquivariance, FieldBatchNorm) {
  const GroupSpec g = group();
  FieldBatchNorm norm(3, g.dihedral());
  norm->to(GetParam().dtype);
  {
    torch::NoGradGuard no_grad;
    norm->weight.normal_();
    norm->bias.normal_();
  }
  // A large common offset, as the floor's response has: the statistics must still be exact.
  const torch::Tensor x = randn({4, 3 * g.order(), 6, 6}) + 5.0;
  const torch::Tensor y = norm->forward(x);
  for (int e = 0; e < g.order(); ++e) {
    EXPECT_LT(max_abs_diff(norm->forward(transform_regular(g, e, x)), transform_regular(g, e, y)), 10 * GetParam().tol)
        << "train, element " << e;
  }
  norm->eval();
  const torch::Tensor z = norm->forward(x);
  for (int e = 0; e < g.order(); ++e) {
    EXPECT_LT(max_abs_diff(norm->forward(transform_regular(g, e, x)), transform_regular(g, e, z)), GetParam().tol)
        << "eval, element " << e;
  }
}

TEST_P(LayerEquivariance, ActionHead) {
  const GroupSpec g = group();
  ActionHead head(ActionHeadOptions(6).dihedral(g.dihedral()));
  prepare(head);
  EXPECT_EQ(head->bias.numel(), g.dihedral() ? 2 : 3);
  const torch::Tensor v = randn({4, 6 * g.order(), 1, 1});
  const torch::Tensor a = head->forward(v);
  ASSERT_EQ(a.sizes(), (std::vector<int64_t>{4, 5}));
  EXPECT_GT(a.abs().min().item<double>(), 1e-4);  // no component is identically zero
  for (int e = 0; e < g.order(); ++e) {
    EXPECT_LT(max_abs_diff(head->forward(transform_regular(g, e, v)), transform_action(g, e, a)), GetParam().tol)
        << "element " << e;
  }
  // Biases land only on the trivial outputs.
  const torch::Tensor zero = head->forward(torch::zeros_like(v));
  EXPECT_EQ(zero.select(1, 1).abs().max().item<double>(), 0.0);
  EXPECT_EQ(zero.select(1, 2).abs().max().item<double>(), 0.0);
  if (g.dihedral()) {
    EXPECT_EQ(zero.select(1, 4).abs().max().item<double>(), 0.0);
  }
}

TEST_P(LayerEquivariance, SmallStack) {
  const GroupSpec g = group();
  const bool d = g.dihedral();
  LiftingConv lift(LiftingConvOptions(2, 3).dihedral(d));
  GroupConv conv(GroupConvOptions(3, 4).padding(0).dihedral(d));
  GroupPool gpool(d);
  prepare(lift);
  prepare(conv);
  auto net = [&](const torch::Tensor& x) {
    torch::Tensor h = F::max_pool2d(torch::relu(lift->forward(x)), F::MaxPool2dFuncOptions(2));
    return gpool->forward(torch::relu(conv->forward(h)));
  };
  const torch::Tensor x = randn({2, 2, 16, 16});
  const torch::Tensor y = net(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 4, 6, 6}));
  for (int e = 0; e < g.order(); ++e)
    EXPECT_LT(max_abs_diff(net(transform_trivial(g, e, x)), transform_trivial(g, e, y)), GetParam().tol);
}

INSTANTIATE_TEST_SUITE_P(Groups, LayerEquivariance,
                         testing::Values(Case{true, torch::kFloat64, 1e-10}, Case{true, torch::kFloat32, 1e-4},
                                         Case{false, torch::kFloat64, 1e-10}, Case{false, torch::kFloat32, 1e-4}),
                         case_name);

// A C4 layer is not D4-equivariant: the reflection test must be able to fail.
TEST(LayerEquivarianceSanity, C4LayerIsNotReflectionEquivariant) {
  torch::manual_seed(11);
  const GroupSpec c4 = GroupSpec::cyclic4();
  LiftingConv lift(LiftingConvOptions(1, 2).dihedral(false));
  const torch::Tensor x = torch::randn({1, 1, 8, 8});
  const torch::Tensor flipped = lift->forward(x.flip({-1}));
  // The best a flip could do is a channel relabelling; the spatially flipped output is not one.
  const torch::Tensor y = lift->forward(x).flip({-1});
  double best = 1e9;
  for (int e = 0; e < 4; ++e) {
    const torch::Tensor perm = torch::tensor(c4.regular_permutation(e), torch::kLong);
    const torch::Tensor relabel = torch::cat({perm, perm + 4});
    best = std::min(best, max_abs_diff(flipped, y.index_select(1, relabel)));
  }
  EXPECT_GT(best, 1e-3);
}

// FieldBatchNorm is batch normalisation of the fields viewed as channels of (B, F, |G| H, W):
// the same outputs, gradients and running statistics as libtorch's own, through its own backward.
TEST(FieldBatchNormTest, MatchesBatchNormOverEachFieldsChannelsAndPixels) {
  torch::manual_seed(11);
  for (bool dihedral : {true, false}) {
    const int64_t n = GroupSpec(dihedral).order(), fields = 3;
    FieldBatchNorm norm(fields, dihedral);
    torch::nn::BatchNorm2d reference(fields);
    norm->to(torch::kFloat64);
    reference->to(torch::kFloat64);
    {
      torch::NoGradGuard no_grad;
      norm->weight.normal_();
      norm->bias.normal_();
      reference->weight.copy_(norm->weight);
      reference->bias.copy_(norm->bias);
    }
    for (int step = 0; step < 3; ++step) {
      const torch::Tensor x = (torch::randn({5, fields * n, 4, 4}, torch::kFloat64) * 0.1 + 3.0).requires_grad_();
      const torch::Tensor probe = torch::randn({5, fields * n, 4, 4}, torch::kFloat64);
      const torch::Tensor y = norm->forward(x);
      const torch::Tensor x_ref = x.detach().clone().requires_grad_();
      const torch::Tensor y_ref = reference->forward(x_ref.view({5, fields, n * 4, 4})).view({5, fields * n, 4, 4});
      EXPECT_LT(max_abs_diff(y, y_ref), 1e-12);
      (y * probe).sum().backward();
      (y_ref * probe).sum().backward();
      EXPECT_LT(max_abs_diff(x.grad(), x_ref.grad()), 1e-12) << step;
      EXPECT_LT(max_abs_diff(norm->weight.grad(), reference->weight.grad()), 1e-11);
      EXPECT_LT(max_abs_diff(norm->bias.grad(), reference->bias.grad()), 1e-11);
      norm->weight.mutable_grad().zero_(), norm->bias.mutable_grad().zero_();
      reference->weight.mutable_grad().zero_(), reference->bias.mutable_grad().zero_();
    }
    EXPECT_LT(max_abs_diff(norm->running_mean, reference->running_mean), 1e-12);
    EXPECT_LT(max_abs_diff(norm->running_var, reference->running_var), 1e-12);
    norm->eval();
    reference->eval();
    const torch::Tensor x = torch::randn({2, fields * n, 4, 4}, torch::kFloat64);
    EXPECT_LT(max_abs_diff(norm->forward(x), reference->forward(x.view({2, fields, n * 4, 4})).view(x.sizes())), 1e-12);
  }
}

// Precise statistics are the plain average of the batches since begin: nothing of the
// momentum average before it remains, and after end the momentum average resumes.
TEST(FieldBatchNormTest, PreciseStatisticsAverageTheBatchesSinceBegin) {
  torch::manual_seed(12);
  const int64_t n = GroupSpec(true).order(), fields = 2;
  for (const auto dtype : {torch::kFloat64, torch::kFloat32}) {  // the generic ops, and the fused passes
    FieldBatchNorm norm(fields, true);
    norm->to(dtype);
    torch::NoGradGuard no_grad;
    norm->forward(torch::randn({4, fields * n, 3, 3}, dtype) * 5.0 + 7.0);  // a trail to be forgotten
    std::vector<torch::Tensor> batches;
    for (int k = 0; k < 3; ++k) batches.push_back(torch::randn({4, fields * n, 3, 3}, dtype) * (k + 1.0) + k);
    norm->begin_precise_statistics();
    for (const torch::Tensor& b : batches) norm->forward(b);
    norm->end_precise_statistics();
    torch::Tensor mean = torch::zeros({fields}, torch::kFloat64), var = torch::zeros({fields}, torch::kFloat64);
    const double unbiased = 4.0 * n * 9 / (4.0 * n * 9 - 1);
    for (const torch::Tensor& b : batches) {
      const torch::Tensor per_field =
          b.to(torch::kFloat64).view({4, fields, n * 9}).transpose(0, 1).reshape({fields, -1});
      mean += per_field.mean(1) / 3.0;
      var += per_field.var(1, /*unbiased=*/false) * unbiased / 3.0;
    }
    const double tol = dtype == torch::kFloat64 ? 1e-12 : 1e-5;
    EXPECT_LT(max_abs_diff(norm->running_mean.to(torch::kFloat64), mean), tol);
    EXPECT_LT(max_abs_diff(norm->running_var.to(torch::kFloat64), var), tol);
    // Momentum again: the next batch moves the statistics a tenth of the way.
    const torch::Tensor before = norm->running_mean.to(torch::kFloat64).clone();
    const torch::Tensor next = torch::full({4, fields * n, 3, 3}, 10.0, dtype);
    norm->forward(next);
    EXPECT_LT(max_abs_diff(norm->running_mean.to(torch::kFloat64), before * 0.9 + 1.0), tol);
  }
}

// The fused CPU passes serve contiguous and channels-last maps; anything else (and CUDA) takes
// the same arithmetic as ATen ops. Both give the same outputs and gradients.
TEST(FieldBatchNormTest, TheFusedPassesAndTheGenericOpsAgree) {
  torch::manual_seed(13);
  FieldBatchNorm norm(3);
  norm->to(torch::kFloat64);
  {
    torch::NoGradGuard no_grad;
    norm->weight.normal_();
    norm->bias.normal_();
  }
  const torch::Tensor wide = torch::randn({4, 24, 5, 10}, torch::kFloat64) + 2.0;
  const torch::Tensor probe = torch::randn({4, 24, 5, 5}, torch::kFloat64);
  const torch::Tensor strided = wide.narrow(3, 0, 5).requires_grad_(false);  // neither layout: generic ops
  ASSERT_FALSE(strided.is_contiguous() || strided.is_contiguous(torch::MemoryFormat::ChannelsLast));
  std::vector<torch::Tensor> outputs, grads;
  for (const torch::Tensor& input :
       {strided, strided.contiguous(), strided.contiguous(torch::MemoryFormat::ChannelsLast)}) {
    const torch::Tensor x = input.detach().requires_grad_();
    const torch::Tensor y = norm->forward(x);
    (y * probe).sum().backward();
    outputs.push_back(y);
    grads.push_back(x.grad());
  }
  for (std::size_t i = 1; i < outputs.size(); ++i) {
    EXPECT_LT(max_abs_diff(outputs[i], outputs[0]), 1e-12) << i;
    EXPECT_LT(max_abs_diff(grads[i], grads[0]), 1e-12) << i;
  }
}

TEST(FieldBatchNormTest, KeepsABf16InputsDtypeAndLayoutAndItsStatisticsExact) {
  torch::manual_seed(12);
  FieldBatchNorm norm(2);
  const torch::Tensor x32 = torch::randn({8, 16, 6, 6}) * 0.01 + 4.0;  // mean 400 x the spread
  const torch::Tensor x = x32.to(torch::kBFloat16).contiguous(torch::MemoryFormat::ChannelsLast);
  const torch::Tensor y = norm->forward(x);
  EXPECT_EQ(y.scalar_type(), torch::kBFloat16);
  // Normalised: unit spread per field although bf16 holds the mean to only 3 digits.
  const torch::Tensor per_field = y.to(torch::kFloat64).view({8, 2, 8, 36}).transpose(0, 1).reshape({2, -1});
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(per_field[f].std(false).item<double>(), 1.0, 0.05) << f;
    EXPECT_NEAR(per_field[f].mean().item<double>(), 0.0, 0.05) << f;
  }
}

}  // namespace
}  // namespace seil::nn
