#include <gtest/gtest.h>

#include <cmath>

#include "seil/augment/held_object.h"
#include "seil/core/error.h"
#include "seil/data/training_buffer.h"
#include "seil/obs/projection.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"

namespace seil {
namespace {

// Two expert demonstrations of Block Stacking, with small cameras to keep the test quick.
const std::vector<Episode>& demos() {
  static const std::vector<Episode> episodes = [] {
    sim::SimulationConfig config;
    config.rig = sim::CameraRigConfig::reference(96);
    tasks::Environment env(tasks::make_task("block_stacking"), config);
    return std::vector<Episode>{tasks::expert_episode(env, 11), tasks::expert_episode(env, 12)};
  }();
  return episodes;
}

data::BufferConfig small_config() {
  data::BufferConfig c;
  c.observation.size_px = 32;
  c.rotation.angles_per_sample = 8;
  c.seed = 3;
  return c;
}

std::size_t total_steps() { return demos()[0].num_steps() + demos()[1].num_steps(); }

TEST(TrainingBuffer, EveryExpertStepButAPauseIsJoinedByNTimesMSamples) {
  const data::TrainingBuffer buffer(demos(), small_config(), ActionLimits{});
  const augment::SimulationCounts& c = buffer.counts();
  // The expert's pauses (a step of a millimetre or two to finish a waypoint) keep their
  // expert pair alone.
  EXPECT_GT(c.pauses, 0);
  EXPECT_LT(c.pauses, static_cast<int>(total_steps()) / 5);
  EXPECT_EQ(buffer.size(), total_steps() * 5 - c.pauses * 4);
  EXPECT_EQ(c.expert, static_cast<int>(total_steps()));
  EXPECT_EQ(c.simulated + c.balanced, (static_cast<int>(total_steps()) - c.pauses) * 4);
  EXPECT_GT(c.simulated, 0);
  // The grasp and the release cannot be simulated (the cube touches its support): those steps
  // are balanced with copies.
  EXPECT_GT(c.rejected_holding, 0);
  EXPECT_EQ(c.balanced, c.rejected);
  data::BufferConfig no_ts = small_config();
  no_ts.transition_simulation = false;
  EXPECT_EQ(data::TrainingBuffer(demos(), no_ts, ActionLimits{}).size(), total_steps());
}

TEST(TrainingBuffer, SimulatedSamplesShowTheGripperWhereTheirPoseIs) {
  const data::TrainingBuffer buffer(demos(), small_config(), ActionLimits{});
  int simulated = 0;
  for (std::size_t i = 0; i < buffer.size(); ++i) {
    const data::TrainingSample& s = buffer.sample(i);
    if (s.origin != augment::SampleOrigin::kSimulated) continue;
    ++simulated;
    const Pose& real = demos()[s.episode].observations[s.step].robot.pose;
    // Within a few noisy steps of the real pose, rendered from the real step's cloud.
    EXPECT_LT((s.robot.pose.position() - real.position()).norm(), 0.12);
    EXPECT_EQ(s.image.size, 32);
    for (float u : s.action) EXPECT_LE(std::abs(u), 1.0f);
  }
  EXPECT_GT(simulated, 0);
}

TEST(TrainingBuffer, WithHoldingOnSimulatedStepsSeeTheCubeCarriedToTheirPose) {
  data::BufferConfig config = small_config();
  config.ts.holding = false;
  const data::TrainingBuffer paper(demos(), config, ActionLimits{});
  config.ts.holding = true;
  const data::TrainingBuffer carried(demos(), config, ActionLimits{});
  ASSERT_EQ(carried.size(), paper.size());
  // Only the grasp and the release, where the cube touches its support, stay refused.
  EXPECT_GT(carried.counts().rejected_holding, 0);
  EXPECT_LT(carried.counts().rejected_holding, paper.counts().rejected_holding / 3);
  int checked = 0, differs = 0;
  for (std::size_t i = 0; i < carried.size(); ++i) {
    const data::TrainingSample& s = carried.sample(i);
    if (s.origin != augment::SampleOrigin::kSimulated || !s.robot.holding) continue;
    const Observation& real = demos()[s.episode].observations[s.step];
    const PointCloud cloud = state_cloud(real, config.fusion);
    const augment::HeldObject held = augment::split_held_object(cloud, real.robot);
    ASSERT_TRUE(held.separable) << "sample " << i;
    EXPECT_EQ(s.image.depth_m,
              obs::project(augment::carried_to(held, s.robot.pose), s.robot, config.observation).depth_m);
    differs += s.image.depth_m != obs::project(cloud, s.robot, config.observation).depth_m;
    ++checked;
  }
  EXPECT_GT(checked, 20);
  EXPECT_GT(differs, checked / 2);  // a cube left where it was looks otherwise
}

TEST(TrainingBuffer, BatchesHaveTheLayoutAndAreReproducible) {
  const data::TrainingBuffer buffer(demos(), small_config(), ActionLimits{});
  Rng a(9), b(9), c(10);
  const data::Batch x = buffer.batch(16, a), y = buffer.batch(16, b), z = buffer.batch(16, c);
  EXPECT_EQ(x.images.size(), 16u * 2 * 32 * 32);
  EXPECT_EQ(x.actions.size(), 16u * 5);
  EXPECT_EQ(x.images, y.images);
  EXPECT_EQ(x.actions, y.actions);
  EXPECT_NE(x.indices, z.indices);
  for (int k = 0; k < 16; ++k) {
    const float holding = x.images[(2 * k + 1) * 32 * 32];
    EXPECT_EQ(holding, buffer.sample(x.indices[k]).image.holding);
    for (int p = 0; p < 32 * 32; ++p) ASSERT_EQ(x.images[(2 * k + 1) * 32 * 32 + p], holding);
    for (int j = 0; j < 5; ++j) EXPECT_LE(std::abs(x.actions[5 * k + j]), 1.0f);
  }
  // The same buffer built again from the same seed holds the same samples.
  const data::TrainingBuffer again(demos(), small_config(), ActionLimits{});
  Rng d(9);
  EXPECT_EQ(again.batch(16, d).images, x.images);
  EXPECT_THROW(buffer.batch(0, d), Error);
}

TEST(TrainingBuffer, AugmentationDrawsFromEachSamplesFixedAngles) {
  const data::TrainingBuffer buffer(demos(), small_config(), ActionLimits{});
  EXPECT_EQ(buffer.choices(), 9);
  EXPECT_EQ(buffer.angle(0, 0), 0.0);
  const data::TrainingSample same = buffer.augmented(0, 0);
  EXPECT_EQ(same.image.depth_m, buffer.sample(0).image.depth_m);
  for (int k = 1; k < 9; ++k) {
    EXPECT_EQ(buffer.angle(5, k), augment::sample_angle(buffer.sample(5).angle_seed, k - 1));
    const data::TrainingSample t = buffer.augmented(5, k);
    const double theta = buffer.angle(5, k);
    EXPECT_NEAR(t.robot.pose.yaw, buffer.sample(5).robot.pose.yaw + theta, 1e-12);
    const NormalizedAction want = augment::rotate_action(buffer.sample(5).action, theta, augment::OutOfBoxRule::kScale);
    EXPECT_EQ(t.action, want);
  }
  Rng rng(1);
  const data::Batch batch = buffer.batch(64, rng);
  int rotated = 0;
  for (float a : batch.angles) rotated += a != 0.0f;
  EXPECT_GT(rotated, 40);  // 8 of 9 choices rotate
}

TEST(TrainingBuffer, ReprojectionAgreesWithImageResampling) {
  data::BufferConfig config = small_config();
  config.rotation.reproject = true;
  const data::TrainingBuffer reprojected(demos(), config, ActionLimits{});
  const data::TrainingBuffer resampled(demos(), small_config(), ActionLimits{});
  ASSERT_EQ(reprojected.size(), resampled.size());
  double diff = 0;
  int n = 0;
  for (std::size_t i = 0; i < reprojected.size(); i += 7) {
    const data::TrainingSample a = reprojected.augmented(i, 3), b = resampled.augmented(i, 3);
    EXPECT_EQ(a.action, b.action);
    for (std::size_t p = 0; p < a.image.depth_m.size(); ++p) diff += std::abs(a.image.depth_m[p] - b.image.depth_m[p]);
    n += static_cast<int>(a.image.depth_m.size());
  }
  EXPECT_LT(diff / n, 0.01);  // metres: the two renderings of a turned scene agree on average
  EXPECT_GT(reprojected.memory_bytes(), resampled.memory_bytes());
}

}  // namespace
}  // namespace seil
