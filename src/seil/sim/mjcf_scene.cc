#include "seil/sim/mjcf_scene.h"

#include <fmt/format.h>

#include <vector>

#include "seil/core/error.h"
#include "seil/sim/gripper.h"

namespace seil {

std::string mjcf_numbers(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) {
    if (!out.empty()) out += ' ';
    out += fmt::format("{:.10g}", v);
  }
  return out;
}

std::string scene_xml(const SceneObjects& objects) {
  // Contact settings measured reliable for grasping (docs/tasks.md): elliptic cone,
  // impratio 10, friction 1 / 0.005 / 0.0001, timestep 0.002 with Euler.
  std::string xml = R"(<mujoco model="seil">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="Euler" cone="elliptic" impratio="10"/>
  <size njmax="3000" nconmax="600"/>
  <visual>
    <global offwidth="640" offheight="640"/>
    <quality shadowsize="1024"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <default>
    <geom friction="1 0.005 0.0001" condim="4"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.80 0.76 0.68" rgb2="0.62 0.58 0.52" width="256" height="256"/>
    <material name="table" texture="grid" texrepeat="8 8"/>
)";
  xml += objects.asset_xml;
  xml += R"(  </asset>
  <worldbody>
    <light pos="0.45 0 1.5" dir="0 0 -1" directional="true" diffuse="0.7 0.7 0.7" specular="0.1 0.1 0.1"/>
    <geom name="table" type="plane" size="1 1 0.01" material="table"/>
)";
  xml += gripper_mjcf_body(start_pose());
  xml += objects.worldbody_xml;
  xml += "  </worldbody>\n";
  xml += gripper_mjcf_extras();
  xml += "</mujoco>\n";
  return xml;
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

}  // namespace seil
