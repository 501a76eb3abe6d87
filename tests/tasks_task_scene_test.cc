#include <gtest/gtest.h>

#include "seil/core/error.h"
#include "seil/tasks/environment.h"
#include "seil/tasks/objects.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/task_scene.h"

namespace seil {
namespace {

TEST(TaskScenes, EveryTasksSceneCompilesWithTheBodiesTheTaskNames) {
  for (const std::string& name : tasks::task_names()) {
    SCOPED_TRACE(name);
    const auto task = tasks::make_task(name);
    const std::string xml = sim::scene_xml(task->scene());
    EXPECT_EQ(xml.find("<include"), std::string::npos);
    const sim::ModelPtr model = sim::compile_mjcf(xml);
    for (const std::string& body : task->object_bodies()) {
      const int id = mj_name2id(model.get(), mjOBJ_BODY, body.c_str());
      ASSERT_GE(id, 0) << body;
      EXPECT_EQ(model->body_parentid[id], 0) << body << " is not a root body";
    }
    for (const char* body : {"gripper", "gripper_target"}) EXPECT_GE(mj_name2id(model.get(), mjOBJ_BODY, body), 0);
    EXPECT_GE(mj_name2id(model.get(), mjOBJ_GEOM, "table"), 0);
  }
}

TEST(TaskScenes, EachTaskFolderHasItsSceneFile) {
  for (const std::string& name : tasks::task_names())
    EXPECT_EQ(tasks::task_mjcf_files().count(name + ".xml"), 1u) << name;
}

TEST(TaskScenes, TheCubesAre5cmAsTheirSceneFilesSay) {
  for (const std::string& name : {"block_stacking", "block_in_bowl"}) {
    tasks::Environment env(tasks::make_task(name));
    EXPECT_EQ(tasks::cube_half_side(env.sim(), 0), 0.025) << name;
  }
  tasks::Environment drawer(tasks::make_task("drawer_opening"));
  EXPECT_THROW(tasks::cube_half_side(drawer.sim(), 0), Error);
}

}  // namespace
}  // namespace seil
