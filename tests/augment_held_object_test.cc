#include <gtest/gtest.h>

#include <cmath>

#include "seil/augment/held_object.h"
#include "seil/augment/transition_simulation.h"

namespace seil {
namespace {

void add_floor(PointCloud* cloud) {
  for (double x = 0.2; x <= 0.7; x += 0.004)
    for (double y = -0.25; y <= 0.25; y += 0.004) cloud->push_back(Eigen::Vector3f(x, y, 0.0f), kSegmentTable);
}

// The surface of a 5 cm cube, sampled every 2.5 mm.
void add_cube(PointCloud* cloud, const Eigen::Vector3d& centre_W, SegmentLabel label) {
  for (double x = -0.025; x <= 0.0251; x += 0.0025)
    for (double y = -0.025; y <= 0.0251; y += 0.0025)
      for (double z = -0.025; z <= 0.0251; z += 0.0025) {
        const bool surface = std::abs(x) > 0.024 || std::abs(y) > 0.024 || std::abs(z) > 0.024;
        if (surface) cloud->push_back((centre_W + Eigen::Vector3d(x, y, z)).cast<float>(), label);
      }
}

// A gripper closed on a cube (opening 0.55 grips 5 cm), its tips at the cube's centre.
RobotState gripping(const Pose& pose) {
  RobotState r;
  r.pose = pose;
  r.opening = 0.55;
  r.holding = true;
  return r;
}

int count_label(const PointCloud& cloud, SegmentLabel label) {
  int n = 0;
  for (SegmentLabel s : cloud.segments) n += s == label;
  return n;
}

TEST(HeldObject, ALiftedCubeIsSplitFromTheTableAndTheOtherCube) {
  PointCloud cloud;
  add_floor(&cloud);
  add_cube(&cloud, {0.45, 0.0, 0.12}, kSegmentObject0);
  add_cube(&cloud, {0.55, 0.1, 0.025}, kSegmentObject0 + 1);
  cloud.push_back(Eigen::Vector3f(0.45f, 0.0f, -1e30f), kSegmentTable);  // far off: a voxel at the edge, no overflow
  const augment::HeldObject h = augment::split_held_object(cloud, gripping({0.45, 0.0, 0.12, 0.3}));
  ASSERT_TRUE(h.separable);
  EXPECT_EQ(h.held.size(), static_cast<std::size_t>(count_label(cloud, kSegmentObject0)));
  EXPECT_EQ(count_label(h.held, kSegmentObject0), static_cast<int>(h.held.size()));
  EXPECT_EQ(h.rest.size() + h.held.size(), cloud.size());
  EXPECT_EQ(count_label(h.rest, kSegmentObject0 + 1), count_label(cloud, kSegmentObject0 + 1));
}

TEST(HeldObject, ACubeStillOnTheTableCannotBeCarried) {
  PointCloud cloud;
  add_floor(&cloud);
  add_cube(&cloud, {0.45, 0.0, 0.025}, kSegmentObject0);
  EXPECT_FALSE(augment::split_held_object(cloud, gripping({0.45, 0.0, 0.025, 0.0})).separable);
  // Two centimetres above the table, a clear voxel lies between them.
  PointCloud lifted;
  add_floor(&lifted);
  add_cube(&lifted, {0.45, 0.0, 0.047}, kSegmentObject0);
  EXPECT_TRUE(augment::split_held_object(lifted, gripping({0.45, 0.0, 0.047, 0.0})).separable);
}

TEST(HeldObject, NothingBetweenTheFingersIsNothingToCarry) {
  PointCloud cloud;
  add_floor(&cloud);
  EXPECT_FALSE(augment::split_held_object(cloud, gripping({0.45, 0.0, 0.12, 0.0})).separable);
}

TEST(HeldObject, CarriedPointsKeepTheirPlaceInTheGrippersFrame) {
  PointCloud cloud;
  add_floor(&cloud);
  add_cube(&cloud, {0.45, 0.0, 0.12}, kSegmentObject0);
  const Pose from{0.45, 0.0, 0.12, 0.3};
  const augment::HeldObject h = augment::split_held_object(cloud, gripping(from));
  ASSERT_TRUE(h.separable);
  const Pose to{0.47, -0.015, 0.135, 0.3 + 0.4};
  const PointCloud carried = augment::carried_to(h, to);
  ASSERT_EQ(carried.size(), cloud.size());
  // The rest comes first, unmoved; then each held point, turned by 0.4 rad about the axis and moved.
  for (std::size_t i = 0; i < h.rest.size(); ++i) EXPECT_EQ(carried.p_W[i], h.rest.p_W[i]);
  const double c = std::cos(0.4), s = std::sin(0.4);
  for (std::size_t i = 0; i < h.held.size(); ++i) {
    const Eigen::Vector3f& p = h.held.p_W[i];
    const double dx = p.x() - from.x, dy = p.y() - from.y;
    const Eigen::Vector3d expected(to.x + c * dx - s * dy, to.y + s * dx + c * dy, to.z + (p.z() - from.z));
    EXPECT_LT((carried.p_W[h.rest.size() + i].cast<double>() - expected).norm(), 1e-6);
  }
}

TEST(HeldObject, CarryingIntoAnotherObjectIsNotClear) {
  PointCloud cloud;
  add_floor(&cloud);
  add_cube(&cloud, {0.45, 0.0, 0.12}, kSegmentObject0);
  add_cube(&cloud, {0.45, 0.06, 0.025}, kSegmentObject0 + 1);
  const augment::HeldObject h = augment::split_held_object(cloud, gripping({0.45, 0.0, 0.12, 0.0}));
  ASSERT_TRUE(h.separable);
  EXPECT_TRUE(augment::carried_clear(h, {0.45, 0.0, 0.10, 0.0}));
  EXPECT_FALSE(augment::carried_clear(h, {0.45, 0.06, 0.07, 0.0}));   // into the other cube
  EXPECT_FALSE(augment::carried_clear(h, {0.45, -0.06, 0.02, 0.0}));  // into the table
}

// An episode that carries a cube to the right at 12 cm, with the cube's points in each cloud.
Episode carrying_episode(int steps) {
  Episode e;
  e.success = true;
  Pose p{0.40, 0.0, 0.12, 0.0};
  for (int t = 0; t <= steps; ++t) {
    Observation o;
    o.robot = gripping(p);
    add_floor(&o.cloud);
    add_cube(&o.cloud, p.position(), kSegmentObject0);
    e.observations.push_back(o);
    if (t < steps) {
      e.actions.push_back(Action{0.0, 0.02, 0.0, 0.0, 0.0});
      p.x += 0.02;
    }
  }
  return e;
}

TEST(TransitionSimulation, HoldingStepsAreSimulatedOnlyWithTheHoldingSwitch) {
  const Episode e = carrying_episode(4);
  augment::TransitionSimulationConfig config;
  for (bool holding : {false, true}) {
    config.holding = holding;
    const augment::TransitionSimulator ts(config, ActionLimits{}, Workspace{});
    Rng rng(5);
    augment::SimulationCounts counts;
    for (std::size_t t = 0; t < e.num_steps(); ++t) ts.simulate(e, t, e.observations[t].cloud, rng, &counts);
    if (holding) {
      EXPECT_EQ(counts.rejected_holding, 0);
      EXPECT_EQ(counts.simulated, 4 * 4);  // high above the table, nothing to collide with
    } else {
      EXPECT_EQ(counts.rejected_holding, 4 * 4);
      EXPECT_EQ(counts.simulated, 0);
    }
  }
}

TEST(TransitionSimulation, TheRenderedSamplesAreTheSimulatedOnesWithTheCubeCarriedToTheirPoses) {
  const Episode e = carrying_episode(3);
  const augment::TransitionSimulator ts(augment::TransitionSimulationConfig{}, ActionLimits{}, Workspace{});
  const std::size_t t = 1;
  const auto cloud = std::make_shared<const PointCloud>(e.observations[t].cloud);
  Rng a(9), b(9);
  augment::SimulationCounts counts_a, counts_b;
  const std::vector<augment::SampleSpec> specs = ts.simulate(e, t, *cloud, a, &counts_a);
  const augment::SimulatedStep step = ts.simulate_with_clouds(e, t, cloud, b, &counts_b);
  ASSERT_EQ(step.specs.size(), specs.size());
  ASSERT_EQ(step.clouds.size(), specs.size());
  EXPECT_EQ(counts_b.simulated, counts_a.simulated);
  const augment::HeldObject held = augment::split_held_object(*cloud, e.observations[t].robot);
  ASSERT_TRUE(held.separable);
  int carried = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(step.specs[i].robot.pose.position(), specs[i].robot.pose.position());
    EXPECT_EQ(step.specs[i].action, specs[i].action);
    if (specs[i].origin != augment::SampleOrigin::kSimulated) {
      EXPECT_EQ(step.clouds[i], cloud);  // the step's own cloud, not a copy
      continue;
    }
    ++carried;
    const PointCloud expected = augment::carried_to(held, specs[i].robot.pose);
    ASSERT_EQ(step.clouds[i]->size(), expected.size());
    EXPECT_EQ(step.clouds[i]->p_W, expected.p_W);
    // The cube's centre follows the gripper's tips.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t k = 0; k < expected.size(); ++k)
      if (expected.segments[k] == kSegmentObject0) centre += expected.p_W[k].cast<double>(), ++n;
    ASSERT_GT(n, 0);
    EXPECT_LT((centre / n - specs[i].robot.pose.position()).norm(), 0.003);
  }
  EXPECT_EQ(carried, 4);
}

}  // namespace
}  // namespace seil
