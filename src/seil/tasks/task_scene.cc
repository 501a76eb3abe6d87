#include "seil/tasks/task_scene.h"

namespace seil {

SceneMjcf task_scene(const std::string& file, const MjcfFiles& generated) {
  SceneMjcf scene{file, task_mjcf_files()};
  add_mjcf_files(scene.files, generated);
  return scene;
}

}  // namespace seil
