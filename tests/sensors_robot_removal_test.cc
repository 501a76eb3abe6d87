#include <gtest/gtest.h>

#include "seil/sensors/robot_removal.h"

namespace seil {
namespace {

TEST(RobotRemoval, RemovesEverythingAboveTheGripperAndItsFingers) {
  sensors::RobotRemovalSettings settings;  // min height 0.05, margin 0.01
  // Low gripper, yawed 90 degrees: its fingers separate along world y.
  const RobotState robot{Pose{0.45, 0.0, 0.02, M_PI / 2}, 1.0, false};
  const sensors::RobotMask mask(settings, robot);
  EXPECT_TRUE(mask.removes({0.30f, 0.1f, 0.05f}));    // at the height floor max(0.02, 0.05): the arm
  EXPECT_FALSE(mask.removes({0.30f, 0.1f, 0.049f}));  // below it, away from the gripper: the scene
  // The open finger pads sit at G's x = +-0.05 m, i.e. world y = +-0.05 m, from the tips up 6 cm.
  EXPECT_TRUE(mask.removes({0.45f, 0.05f, 0.03f}));
  EXPECT_TRUE(mask.removes({0.45f, -0.05f, 0.021f}));
  EXPECT_TRUE(mask.removes({0.45f, 0.05f, 0.011f}));          // within the 1 cm margin below the tips
  EXPECT_FALSE(mask.removes({0.45f, 0.05f, 0.005f}));         // beyond it: the table under the finger
  EXPECT_FALSE(mask.removes({0.45f, 0.0f, 0.03f}));           // between the pads: what the gripper grasps
  EXPECT_FALSE(mask.removes({0.45f + 0.03f, 0.05f, 0.03f}));  // beside the pad along G's y (0.01 + 0.01 margin)
}

TEST(RobotRemoval, AHighGripperCropsAtItsOwnHeight) {
  const sensors::RobotMask mask(sensors::RobotRemovalSettings{}, RobotState{Pose{0.45, 0.0, 0.2, 0.0}, 0.0, false});
  EXPECT_TRUE(mask.removes({0.2f, 0.2f, 0.2f}));
  EXPECT_FALSE(mask.removes({0.2f, 0.2f, 0.19f}));  // a tall object under a high gripper stays
}

}  // namespace
}  // namespace seil
