#include "seil/sim/mjcf_scene.h"

#include <fmt/format.h>

#include "seil/core/error.h"
#include "seil/sim/gripper.h"

namespace seil::sim {

std::string mjcf_numbers(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) {
    if (!out.empty()) out += ' ';
    out += fmt::format("{:.10g}", v);
  }
  return out;
}

// The library's own scene files (table_scene.xml), compiled in by CMakeLists.txt.
const MjcfFiles& sim_mjcf_files();

std::string mjcf_worldbody_file(const std::string& bodies) {
  return "<mujoco>\n  <worldbody>\n" + bodies + "  </worldbody>\n</mujoco>\n";
}

std::string scene_xml(const SceneMjcf& scene) {
  MjcfFiles files = sim_mjcf_files();
  files.emplace("gripper.xml", gripper_mjcf(start_pose()));
  add_mjcf_files(files, scene.files);
  return expand_mjcf_includes(scene.file, files);
}

ModelPtr compile_mjcf(const std::string& xml) {
  // mjVFS is about 2 MB: keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "seil_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    throw Error("mujoco: cannot allocate the in-memory scene file");
  }
  const int index = mj_findFileVFS(vfs.get(), name);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[index]));
  char error[1000] = "";
  mjModel* model = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!model) throw Error(std::string("mujoco: scene does not compile: ") + error);
  return ModelPtr(model);
}

}  // namespace seil::sim
