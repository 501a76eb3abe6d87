#include <gtest/gtest.h>

#include "error_of.h"
#include "seil/core/error.h"
#include "seil/sim/mjcf_scene.h"

namespace seil {
namespace {

using testing::error_of;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(MjcfScene, TheTableSceneAndTheGripperCompileIntoASelfContainedText) {
  const sim::SceneMjcf scene{"empty.xml", {{"empty.xml", R"(<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
</mujoco>
)"}}};
  const std::string xml = sim::scene_xml(scene);
  EXPECT_FALSE(contains(xml, "<include"));
  const sim::ModelPtr model = sim::compile_mjcf(xml);
  EXPECT_GE(mj_name2id(model.get(), mjOBJ_GEOM, "table"), 0);
  EXPECT_GE(mj_name2id(model.get(), mjOBJ_BODY, "gripper"), 0);
  EXPECT_EQ(model->opt.timestep, 0.002);
}

TEST(MjcfScene, AFileTheSceneLacksIsAnErrorNamingIt) {
  const sim::SceneMjcf scene{"task.xml", {{"task.xml", "<mujoco>\n  <include file=\"bowl.xml\"/>\n</mujoco>\n"}}};
  const std::string message = error_of([&] { sim::scene_xml(scene); });
  EXPECT_TRUE(contains(message, "'task.xml' includes 'bowl.xml', which is not a scene file")) << message;
}

TEST(MjcfScene, ASceneFileMayNotTakeTheNameOfTheLibrarysOwn) {
  const sim::SceneMjcf scene{"gripper.xml", {{"gripper.xml", "<mujoco/>"}}};
  EXPECT_TRUE(contains(error_of([&] { sim::scene_xml(scene); }), "two scene files named 'gripper.xml'"));
}

TEST(MjcfScene, MujocosMessageNamesWhatDoesNotCompile) {
  const std::string message =
      error_of([] { sim::compile_mjcf("<mujoco><worldbody><geom type=\"nonsense\"/></worldbody></mujoco>"); });
  EXPECT_TRUE(contains(message, "scene does not compile")) << message;
}

}  // namespace
}  // namespace seil
