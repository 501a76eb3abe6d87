// The training diagnostics of the equivariant policy: the isotypic split of regular fields,
// what the (dx, dy) head can see of it, the head's gradients and the per-stage activity.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "seil/nn/equivariant_diagnostics.h"
#include "seil/nn/equivariant_policy.h"
#include "seil/nn/policy.h"

namespace seil::nn {
namespace {

EquivariantPolicyOptions tiny_options(bool dihedral) {
  EquivariantPolicyOptions o;
  o.input_size = 64;
  o.first_pool = false;
  o.n_hidden = 8;
  o.dihedral = dihedral;
  return o;
}

// B x F*|G| features that are the same for every group element of each field. Small integers,
// so that every sum over the group is exact and "zero" can be tested as exactly 0.
torch::Tensor invariant_features(const GroupSpec& g, int64_t batch, int64_t fields) {
  return torch::randint(0, 9, {batch, fields, 1}, torch::kFloat64)
      .expand({batch, fields, g.order()})
      .reshape({batch, -1});
}

TEST(IsotypicEnergy, FeaturesEqualOverTheGroupHaveNoOrientationPartAndGiveAZeroVectorOutput) {
  for (bool dihedral : {true, false}) {
    torch::manual_seed(1);
    const GroupSpec g(dihedral);
    const torch::Tensor v = invariant_features(g, 5, 6);
    const IsotypicEnergy e = isotypic_energy(g, v);
    EXPECT_GT(e.total, 0);
    EXPECT_EQ(e.orientation_share(), 0.0) << dihedral;
    EXPECT_EQ(e.standard, 0.0);
    EXPECT_TRUE(torch::equal(standard_part(g, v), torch::zeros_like(v)));
    ActionHead head(ActionHeadOptions(6).dihedral(dihedral));
    head->to(torch::kFloat64);
    {
      // Full-size weights, still with nothing to read. Quarters keep D4's products exact
      // (its scale sqrt(2/8) is 1/2); C4's sqrt(2/4) rounds, so there the sum is 0 to rounding.
      torch::NoGradGuard no_grad;
      head->vector_weight.copy_(torch::randint(-8, 9, head->vector_weight.sizes(), torch::kFloat64) / 4);
    }
    const torch::Tensor dxy = head->forward(v).narrow(1, 1, 2);
    if (dihedral) {
      EXPECT_TRUE(torch::equal(dxy, torch::zeros({5, 2}, torch::kFloat64))) << dxy;
    } else {
      EXPECT_LT(dxy.abs().max().item<double>(), 1e-14) << dxy;
    }
  }
}

TEST(IsotypicEnergy, TheStandardPartIsAProjectionAndAllTheVectorHeadReads) {
  for (bool dihedral : {true, false}) {
    torch::manual_seed(2);
    const GroupSpec g(dihedral);
    const torch::Tensor v = torch::randn({4, 3 * g.order()}, torch::kFloat64);
    const torch::Tensor p = standard_part(g, v);
    EXPECT_LT((standard_part(g, p) - p).abs().max().item<double>(), 1e-15);
    // Equivariant: P(g . v) = g . P(v) for every element.
    for (int e = 0; e < g.order(); ++e) {
      const torch::Tensor lhs = standard_part(g, transform_regular(g, e, v));
      EXPECT_LT((lhs - transform_regular(g, e, p)).abs().max().item<double>(), 1e-15);
    }
    ActionHead head(ActionHeadOptions(3).dihedral(dihedral));
    head->to(torch::kFloat64);
    const torch::Tensor full = head->forward(v).narrow(1, 1, 2), seen = head->forward(p).narrow(1, 1, 2);
    EXPECT_LT((full - seen).abs().max().item<double>(), 1e-14);
    const IsotypicEnergy e = isotypic_energy(g, v);
    EXPECT_NEAR(e.standard, p.square().sum().item<double>(), 1e-12);
    EXPECT_GT(e.orientation_share(), e.standard_share());  // the sign and (0, 2) irreps hold the rest
  }
}

TEST(HeadGradients, AKnownGradientReachesTheVectorWeights) {
  // One field, one live channel h: dxy = sqrt(2/|G|) rho(h) u, so for the loss c . dxy the
  // gradient on u is sqrt(2/|G|) rho(h)^T c and nothing reaches the scalar rows but their own.
  const GroupSpec g(true);
  for (int h = 0; h < g.order(); ++h) {
    ActionHead head(ActionHeadOptions(1));
    head->to(torch::kFloat64);
    torch::Tensor v = torch::zeros({1, g.order()}, torch::kFloat64);
    v[0][h] = 1.0;
    const torch::Tensor c = torch::tensor({0.3, -0.7}, torch::kFloat64);
    (head->forward(v).narrow(1, 1, 2)[0] * c).sum().backward();
    const std::array<int, 4> m = g.vector_matrix(h);
    const double s = std::sqrt(2.0 / g.order());
    const double expected0 = s * (m[0] * 0.3 + m[2] * -0.7), expected1 = s * (m[1] * 0.3 + m[3] * -0.7);
    const torch::Tensor grad = head->vector_weight.grad();
    EXPECT_NEAR(grad[0][0].item<double>(), expected0, 1e-15) << h;
    EXPECT_NEAR(grad[0][1].item<double>(), expected1, 1e-15) << h;
    const HeadGradients hg = head_gradients(*head);
    EXPECT_NEAR(hg.vector, s * std::sqrt(0.3 * 0.3 + 0.7 * 0.7), 1e-15);
    for (double row : hg.scalar) EXPECT_EQ(row, 0.0);
  }
}

TEST(Diagnose, ASymmetricImageGivesNoVectorPartAndTheLossPerDimensionAveragesToTheLoss) {
  torch::manual_seed(3);
  EquivariantPolicy net(tiny_options(true));
  net->to(torch::kFloat64);
  // An image invariant under D4: the mean of its eight images. Its final features are fixed
  // by every element, so their orientation-dependent share vanishes up to rounding.
  const GroupSpec g(true);
  const torch::Tensor raw = torch::rand({1, 2, 64, 64}, torch::kFloat64);
  torch::Tensor symmetric = torch::zeros_like(raw);
  for (int e = 0; e < g.order(); ++e) symmetric += transform_trivial(g, e, raw) / g.order();
  const torch::Tensor images = torch::cat({symmetric, torch::rand({3, 2, 64, 64}, torch::kFloat64)});
  const torch::Tensor actions = torch::rand({4, 5}, torch::kFloat64) * 2 - 1;
  const auto identity = [](const torch::Tensor& z) { return z; };
  const EquivariantDiagnostics d = diagnose(*net, images.narrow(0, 0, 1), actions.narrow(0, 0, 1), identity);
  EXPECT_EQ(d.stages.size(), 7u);
  EXPECT_LT(d.features.orientation_share(), 1e-20);
  EXPECT_GT(d.feature_rms, 0);
  EXPECT_NEAR(d.stages.back().asymmetric_share, d.features.orientation_share(), 1e-12);
  for (const StageActivity& s : d.stages) {
    EXPECT_LT(s.asymmetric_share, 1e-20);  // a symmetric image has symmetric maps at every stage
    EXPECT_GE(s.dead_channels, 0);
    EXPECT_LE(s.dead_channels, s.zero_share);  // a dead channel's activations are all zeros
    EXPECT_LE(s.zero_share, 1);
  }
  const EquivariantDiagnostics all = diagnose(*net, images, actions, identity);
  EXPECT_GT(all.features.orientation_share(), 1e-6);
  EXPECT_NEAR(all.stages.back().asymmetric_share, all.features.orientation_share(), 1e-12);
  EXPECT_GT(all.stages.front().asymmetric_share, 1e-3);
  double mean = 0;
  for (double l : all.loss_per_dim) mean += l / 5;
  torch::NoGradGuard no_grad;
  EXPECT_NEAR(mean, torch::mse_loss(net->head_output(images), actions).item<double>(), 1e-12);
}

TEST(Diagnose, ReachesTheNetworkOnlyOfEquivariantPolicies) {
  PolicyConfig c;
  c.input_size = 64;
  c.first_pool = false;
  c.n_hidden = 8;
  EXPECT_NE(equivariant_network(*make_policy(c)), nullptr);
  c.architecture = Architecture::kCnn;
  EXPECT_EQ(equivariant_network(*make_policy(c)), nullptr);
}

}  // namespace
}  // namespace seil::nn
