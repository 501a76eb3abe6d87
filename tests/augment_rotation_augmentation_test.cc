#include <gtest/gtest.h>

#include <cmath>

#include "seil/augment/rotation_augmentation.h"
#include "seil/core/d4.h"
#include "seil/core/rng.h"

namespace seil {
namespace {

ObservationImage random_image(int n, std::uint64_t seed) {
  Rng rng(seed);
  ObservationImage image{n, std::vector<float>(n * n), 1.0f};
  for (float& v : image.depth_m) v = static_cast<float>(rng.uniform(0.0, 0.3));
  return image;
}

TEST(RotationAugmentation, QuarterTurnsAreExactRot90sOfImageAndAction) {
  const ObservationImage image = random_image(16, 1);
  const NormalizedAction a{0.5f, 0.3f, -0.7f, 0.2f, -0.4f};
  for (int k = 0; k < 4; ++k) {
    const double theta = k * M_PI / 2;
    const ObservationImage turned = augment::rotate_image(image, theta);
    EXPECT_EQ(turned.depth_m, (D4Element{k, false}.apply_image(image.depth_m, 16))) << k;
    EXPECT_EQ(turned.holding, 1.0f);
    const NormalizedAction b = augment::rotate_action(a, theta, augment::OutOfBoxRule::kScale);
    const auto [x, y] = D4Element{k, false}.apply(a[1], a[2]);
    EXPECT_EQ(b[1], static_cast<float>(x));
    EXPECT_EQ(b[2], static_cast<float>(y));
    EXPECT_EQ(b[0], a[0]);
    EXPECT_EQ(b[3], a[3]);
    EXPECT_EQ(b[4], a[4]);
  }
  // A world turn of +90 degrees moves +x (down the rows) to +y (along the columns).
  const NormalizedAction forward{0.0f, 1.0f, 0.0f, 0.0f, 0.0f};
  const NormalizedAction left = augment::rotate_action(forward, M_PI / 2, augment::OutOfBoxRule::kScale);
  EXPECT_EQ(left[1], 0.0f);
  EXPECT_EQ(left[2], 1.0f);
}

TEST(RotationAugmentation, ContinuousTurnsRotateContentAboutTheGripper) {
  // A bright dot one pixel-row below the centre moves, under a turn of +30 degrees, to where
  // R(30 deg) takes its offset.
  const int n = 64;
  ObservationImage image{n, std::vector<float>(n * n, 0.0f), 0.0f};
  const double u = 10.5, v = 0.5;  // offset of pixel (n/2 + 10, n/2) from the centre, in pixels
  image.at(n / 2 + 10, n / 2) = 1.0f;
  const double theta = M_PI / 6;
  const ObservationImage turned = augment::rotate_image(image, theta);
  const double tu = std::cos(theta) * u - std::sin(theta) * v, tv = std::sin(theta) * u + std::cos(theta) * v;
  double mass = 0, mu = 0, mv = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      mass += turned.at(r, c);
      mu += turned.at(r, c) * (r + 0.5 - n / 2.0);
      mv += turned.at(r, c) * (c + 0.5 - n / 2.0);
    }
  ASSERT_GT(mass, 0.5);
  EXPECT_NEAR(mu / mass, tu, 0.5);
  EXPECT_NEAR(mv / mass, tv, 0.5);
}

TEST(RotationAugmentation, OutOfBoxActionsAreScaledOrClipped) {
  const NormalizedAction diagonal{1.0f, 1.0f, 1.0f, 0.0f, 0.0f};
  bool left = false;
  const NormalizedAction scaled = augment::rotate_action(diagonal, M_PI / 4, augment::OutOfBoxRule::kScale, &left);
  EXPECT_TRUE(left);
  EXPECT_NEAR(scaled[1], 0.0f, 1e-6f);
  EXPECT_NEAR(scaled[2], 1.0f, 1e-6f);
  // (1, 0.8) turned by 0.6 rad is (0.37, 1.23): outside the box.
  const NormalizedAction along{1.0f, 1.0f, 0.8f, 0.0f, 0.0f};
  const NormalizedAction s2 = augment::rotate_action(along, 0.6, augment::OutOfBoxRule::kScale, &left);
  EXPECT_TRUE(left);
  const NormalizedAction c2 = augment::rotate_action(along, 0.6, augment::OutOfBoxRule::kClip, &left);
  EXPECT_TRUE(left);
  // Scaling keeps the direction of the rotated vector; clipping does not.
  const double want = std::atan2(std::sin(0.6) * 1.0 + std::cos(0.6) * 0.8, std::cos(0.6) * 1.0 - std::sin(0.6) * 0.8);
  EXPECT_NEAR(std::atan2(s2[2], s2[1]), want, 1e-6);
  EXPECT_GT(std::abs(std::atan2(c2[2], c2[1]) - want), 0.03);
  EXPECT_FLOAT_EQ(std::max(std::abs(s2[1]), std::abs(s2[2])), 1.0f);
  EXPECT_FLOAT_EQ(c2[2], 1.0f);
  const NormalizedAction small{1.0f, 0.2f, 0.1f, 0.0f, 0.0f};
  augment::rotate_action(small, 1.0, augment::OutOfBoxRule::kScale, &left);
  EXPECT_FALSE(left);
}

TEST(RotationAugmentation, SampleAnglesAreFixedPerSampleAndUniform) {
  EXPECT_EQ(augment::sample_angle(7, 3), augment::sample_angle(7, 3));
  EXPECT_NE(augment::sample_angle(7, 3), augment::sample_angle(7, 4));
  EXPECT_NE(augment::sample_angle(7, 3), augment::sample_angle(8, 3));
  int bins[4] = {0, 0, 0, 0};
  for (int k = 0; k < 4000; ++k) {
    const double a = augment::sample_angle(k, 0);
    ASSERT_GE(a, 0.0);
    ASSERT_LT(a, 2 * M_PI);
    ++bins[static_cast<int>(a / (M_PI / 2))];
  }
  for (int b : bins) EXPECT_NEAR(b, 1000, 120);
  EXPECT_EQ(augment::quarter_turns(3 * M_PI / 2), 3);
  EXPECT_EQ(augment::quarter_turns(-M_PI / 2), 3);
  EXPECT_EQ(augment::quarter_turns(0.1), -1);
}

}  // namespace
}  // namespace seil
