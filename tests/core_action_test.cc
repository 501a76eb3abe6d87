#include <gtest/gtest.h>

#include <cmath>

#include "seil/core/action.h"
#include "seil/core/pose.h"
#include "seil/core/rng.h"

namespace seil {
namespace {

TEST(Action, NormaliseMapsLimitsToUnitBox) {
  const ActionLimits limits;
  const NormalizedAction u = normalize(Action{1.0, 0.02, -0.02, 0.01, -M_PI / 8}, limits);
  EXPECT_FLOAT_EQ(u[0], 1.0f);
  EXPECT_FLOAT_EQ(u[1], 1.0f);
  EXPECT_FLOAT_EQ(u[2], -1.0f);
  EXPECT_FLOAT_EQ(u[3], 0.5f);
  EXPECT_FLOAT_EQ(u[4], -1.0f);
  EXPECT_FLOAT_EQ(normalize(Action{0.0, 0, 0, 0, 0}, limits)[0], -1.0f);
}

TEST(Action, DenormaliseInvertsNormalise) {
  const ActionLimits limits;
  const Action a{0.3, 0.0123, -0.004, 0.019, 0.21};
  const Action b = denormalize(normalize(a, limits), limits);
  EXPECT_NEAR(b.p_open, a.p_open, 1e-7);
  EXPECT_NEAR(b.dx, a.dx, 1e-9);
  EXPECT_NEAR(b.dy, a.dy, 1e-9);
  EXPECT_NEAR(b.dz, a.dz, 1e-9);
  EXPECT_NEAR(b.dyaw, a.dyaw, 1e-7);
}

TEST(Action, ClipIsPerComponent) {
  const Action c = clip_action(Action{1.5, 0.05, -0.05, 0.001, 1.0}, ActionLimits{});
  EXPECT_DOUBLE_EQ(c.p_open, 1.0);
  EXPECT_DOUBLE_EQ(c.dx, 0.02);
  EXPECT_DOUBLE_EQ(c.dy, -0.02);
  EXPECT_DOUBLE_EQ(c.dz, 0.001);
  EXPECT_DOUBLE_EQ(c.dyaw, M_PI / 8);
}

TEST(Pose, WrapAngleAndWorkspace) {
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(0.3), 0.3, 1e-12);
  const Workspace ws;
  EXPECT_TRUE(ws.contains(start_pose().position()));
  EXPECT_FALSE(ws.contains({0.7, 0.0, 0.1}));
  EXPECT_EQ(ws.clip({0.7, -0.3, 0.0}), Eigen::Vector3d(0.65, -0.2, 0.01));
}

TEST(Pose, TransformPutsGripperAxesInWorld) {
  const Pose p{0.4, 0.1, 0.2, M_PI / 2};
  const Eigen::Vector3d x_axis_W = p.transform() * Eigen::Vector3d(1, 0, 0) - p.position();
  EXPECT_NEAR(x_axis_W.y(), 1.0, 1e-12);
  EXPECT_NEAR(x_axis_W.x(), 0.0, 1e-12);
}

TEST(Rng, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(5), b(5), c(6);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(Rng(5).next(), c.next());
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
}

TEST(Rng, NormalHasUnitMoments) {
  Rng rng(11);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = rng.normal();
    sum += v;
    sq += v * v;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
}

}  // namespace
}  // namespace seil
