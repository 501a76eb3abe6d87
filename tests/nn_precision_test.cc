#include <ATen/autocast_mode.h>
#include <gtest/gtest.h>

#include "seil/core/error.h"
#include "seil/nn/d4_layers.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"

namespace seil::nn {
namespace {

PolicyConfig small_equivariant() {
  PolicyConfig c;
  c.architecture = Architecture::kEquivariant;
  c.input_size = 64;
  c.n_hidden = 8;
  c.first_pool = false;
  return c;
}

TEST(Precision, Bf16ActsCloseToFp32AndRestoresTheAutocastState) {
  torch::manual_seed(0);
  auto policy = make_policy(small_equivariant());
  policy->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({3, 2, 64, 64}) * 0.2;
  const torch::Tensor fp32 = policy->act(x);
  ASSERT_FALSE(at::autocast::is_cpu_enabled());
  torch::Tensor bf16;
  {
    const PrecisionScope scope(Precision::kBf16, torch::kCPU);
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    bf16 = policy->act(to_input_layout(x, Precision::kBf16)).to(torch::kFloat32);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_TRUE(to_input_layout(x, Precision::kBf16).is_contiguous(torch::MemoryFormat::ChannelsLast));
  // bf16 keeps 8 bits of mantissa: actions agree to a few hundredths, not exactly.
  const double diff = (bf16 - fp32).abs().max().item<double>();
  EXPECT_LT(diff, 0.05);
  EXPECT_GT(diff, 0.0);  // it did run in another precision
  {
    const PrecisionScope scope(Precision::kFp32, torch::kCPU);
    EXPECT_FALSE(at::autocast::is_cpu_enabled());
    EXPECT_TRUE(torch::equal(policy->act(x), fp32));
  }
}

// Eval mode caches every filter in bf16 and channels-last (so no forward casts or copies
// it); the actions are exactly those of train mode, which builds and casts them each time.
TEST(Precision, Bf16EvalCacheGivesExactlyTheUncachedActions) {
  torch::manual_seed(1);
  auto policy = make_policy(small_equivariant());
  torch::NoGradGuard no_grad;
  const torch::Tensor x = to_input_layout(torch::rand({2, 2, 64, 64}) * 0.2, Precision::kBf16);
  const PrecisionScope scope(Precision::kBf16, torch::kCPU);
  EXPECT_EQ(autocast_compute_dtype(torch::kCPU), at::kBFloat16);
  policy->train();
  const torch::Tensor uncached = policy->act(x);
  policy->eval();
  const torch::Tensor cached = policy->act(x);
  EXPECT_TRUE(torch::equal(cached, uncached));
  int convs = 0;
  for (const auto& m : policy->modules()) {
    if (auto* conv = dynamic_cast<detail::GatheredConvImpl*>(m.get())) {
      const torch::Tensor filter = conv->dense_filter(torch::MemoryFormat::ChannelsLast);
      EXPECT_EQ(filter.scalar_type(), at::kBFloat16);
      EXPECT_TRUE(filter.is_contiguous(torch::MemoryFormat::ChannelsLast));
      ++convs;
    }
  }
  EXPECT_EQ(convs, 7);
  EXPECT_TRUE(torch::equal(policy->act(x), cached));  // from the cache
}

TEST(Precision, Bf16TrainingStepGivesFp32GradientsOnFp32Weights) {
  torch::manual_seed(0);
  auto policy = make_policy(small_equivariant());
  policy->train();
  torch::optim::SGD sgd(policy->parameters(), torch::optim::SGDOptions(0.0));
  const torch::Tensor x = torch::rand({4, 2, 64, 64}) * 0.2;
  const torch::Tensor y = torch::rand({4, 5}) * 2 - 1;
  const torch::Tensor loss = train_step(*policy, sgd, x, y, Precision::kBf16);
  EXPECT_FALSE(loss.requires_grad());
  EXPECT_TRUE(std::isfinite(loss.item<double>()));
  for (const auto& p : policy->parameters()) {
    EXPECT_EQ(p.scalar_type(), torch::kFloat32);
    ASSERT_TRUE(p.grad().defined());
    EXPECT_EQ(p.grad().scalar_type(), torch::kFloat32);
  }
}

TEST(Precision, ItsNamesReadBackAndAnUnknownOneIsAnError) {
  for (const Precision p : {Precision::kFp32, Precision::kBf16}) {
    EXPECT_EQ(parse_enum<Precision>(name_of(p), "precision"), p);
  }
  EXPECT_EQ(std::string(name_of(Precision::kBf16)), "bf16");
  try {
    parse_enum<Precision>("fp16", "precision");
    ADD_FAILURE() << "no error for fp16";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown precision 'fp16' (known: fp32 or bf16)");
  }
  EXPECT_FALSE(autocast_compute_dtype(torch::kCPU).has_value());
}

// The flags reach every thread of the pool: an elementwise product large enough to be split
// over all of them gives exact zeros where its results would be denormal, and denormals
// again once the flags are cleared.
TEST(Precision, FlushDenormalReachesEveryPoolThread) {
  torch::set_num_threads(2);
  const torch::Tensor tiny = torch::full({1 << 20}, 1e-30f);
  ASSERT_GT((tiny * 1e-10f).abs().min().item<float>(), 0.0f);  // denormal, not zero
  if (!set_flush_denormal_on_all_threads(true)) GTEST_SKIP() << "this CPU cannot flush denormals";
  EXPECT_EQ((tiny * 1e-10f).abs().max().item<float>(), 0.0f);
  EXPECT_FLOAT_EQ((tiny * 1e-5f).abs().min().item<float>(), 1e-30f * 1e-5f);  // normal floats are untouched
  set_flush_denormal_on_all_threads(false);
  EXPECT_GT((tiny * 1e-10f).abs().min().item<float>(), 0.0f);
}

}  // namespace
}  // namespace seil::nn
