#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "seil/core/error.h"
#include "seil/eval/policy_fit.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"

namespace seil {
namespace {

const data::TrainingBuffer& buffer() {
  static const data::TrainingBuffer b = [] {
    sim::SimulationConfig sim;
    sim.rig = sim::CameraRigConfig::reference(64);
    tasks::Environment env(tasks::make_task("block_stacking"), sim);
    data::BufferConfig c;
    c.observation.size_px = 32;
    c.transition_simulation = false;
    return data::TrainingBuffer({tasks::expert_episode(env, 21)}, c, ActionLimits{});
  }();
  return b;
}

// Acts [holding flag, mean depth of the image, c, c, c]: each action depends on its own
// image, so a sample paired with another's image shows in the error.
class EchoPolicy : public nn::PolicyImpl {
 public:
  explicit EchoPolicy(float c) : c_(c) {}
  torch::Tensor act(const torch::Tensor& images) override {
    const torch::Tensor x = images.contiguous();
    const int64_t b = x.size(0);
    return torch::stack({x.select(1, 1).mean({1, 2}), x.select(1, 0).mean({1, 2}), torch::full({b}, c_),
                         torch::full({b}, c_), torch::full({b}, c_)},
                        1)
        .clamp(-1.0, 1.0);
  }
  torch::Tensor loss(const torch::Tensor&, const torch::Tensor&) override { return torch::zeros({}); }

 private:
  float c_;
};

TEST(PolicyFit, ErrorsPairEachSampleWithItsOwnImageInEveryBatching) {
  const data::TrainingBuffer& b = buffer();
  ASSERT_GT(b.size(), 10u);
  std::array<double, 5> expected{};
  for (std::size_t i = 0; i < b.size(); ++i) {
    const data::TrainingSample& s = b.sample(i);
    const double depth = std::accumulate(s.image.depth_m.begin(), s.image.depth_m.end(), 0.0) / s.image.depth_m.size();
    const double act[5] = {s.image.holding, std::clamp(depth, -1.0, 1.0), 0.25, 0.25, 0.25};
    for (int d = 0; d < 5; ++d) expected[d] += std::pow(act[d] - s.action[d], 2) / b.size();
  }
  EchoPolicy policy(0.25f);
  for (int batch : {1, 7, 256}) {
    const eval::PolicyFit fit = eval::measure_policy_fit(policy, b, torch::kCPU, nn::Precision::kFp32, batch);
    EXPECT_EQ(fit.samples, static_cast<int>(b.size()));
    for (int d = 0; d < 5; ++d) EXPECT_NEAR(fit.dims[d].mse, expected[d], 1e-6) << "batch " << batch << " dim " << d;
    EXPECT_NEAR(fit.mse(), std::accumulate(expected.begin(), expected.end(), 0.0) / 5, 1e-6);
  }
}

TEST(PolicyFit, AConstantActionExplainsNothingOnlyAtTheLabelsMean) {
  const data::TrainingBuffer& b = buffer();
  // The labels of dz: a constant at their mean has error = their variance.
  double mean = 0.0, sq = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double y = b.sample(i).action[3];
    mean += y / b.size();
    sq += y * y / b.size();
  }
  ASSERT_GT(sq - mean * mean, 1e-3) << "the demonstration moves in z";
  EchoPolicy at_mean(static_cast<float>(mean));
  const eval::DimensionFit dz = eval::measure_policy_fit(at_mean, b, torch::kCPU, nn::Precision::kFp32).dims[3];
  EXPECT_NEAR(dz.label_variance, sq - mean * mean, 1e-9);
  EXPECT_NEAR(dz.mse, dz.label_variance, 1e-6);
  EXPECT_NEAR(dz.explained(), 0.0, 1e-4);
  // Half a unit off the mean (towards 0, so that no clipping enters): 0.25 more error.
  EchoPolicy off(static_cast<float>(mean > 0 ? mean - 0.5 : mean + 0.5));
  const eval::DimensionFit worse = eval::measure_policy_fit(off, b, torch::kCPU, nn::Precision::kFp32).dims[3];
  EXPECT_NEAR(worse.mse, dz.label_variance + 0.25, 1e-6);
  EXPECT_NEAR(worse.explained(), -0.25 / dz.label_variance, 1e-4);
  EXPECT_TRUE(std::isnan(eval::DimensionFit{0.0, 0.0}.explained()));
}

TEST(PolicyFit, RejectsAnEmptyBufferAndABadBatch) {
  EchoPolicy policy(0.0f);
  EXPECT_THROW(eval::measure_policy_fit(policy, data::TrainingBuffer({}, data::BufferConfig{}, ActionLimits{}),
                                        torch::kCPU, nn::Precision::kFp32),
               Error);
  EXPECT_THROW(eval::measure_policy_fit(policy, buffer(), torch::kCPU, nn::Precision::kFp32, 0), Error);
}

}  // namespace
}  // namespace seil
