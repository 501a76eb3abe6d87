#include "seil/tasks/task_scene.h"

namespace seil::tasks {

sim::SceneMjcf task_scene(const std::string& file, const sim::MjcfFiles& generated) {
  sim::SceneMjcf scene{file, task_mjcf_files()};
  sim::add_mjcf_files(scene.files, generated);
  return scene;
}

}  // namespace seil::tasks
