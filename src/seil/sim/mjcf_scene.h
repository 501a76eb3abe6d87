#pragma once
// Builds the MJCF of a scene (physics options, table, the gripper, and a task's objects)
// and compiles it with MuJoCo. MuJoCo 2.2.2 has no load-from-string, so the XML goes
// through an in-memory virtual file system.
#include <mujoco/mujoco.h>

#include <memory>
#include <string>

namespace seil {

// What a task adds to the scene: bodies under <worldbody> (each object a root body
// with a freejoint, named as the task lists it) and anything for <asset>.
struct SceneObjects {
  std::string worldbody_xml;
  std::string asset_xml;
};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// The whole scene's MJCF text.
std::string scene_xml(const SceneObjects& objects);

// Compiles MJCF text; throws seil::Error with MuJoCo's message on failure.
ModelPtr compile_mjcf(const std::string& xml);

// Formats numbers for MJCF attributes with round-trip precision.
std::string mjcf_numbers(std::initializer_list<double> values);

}  // namespace seil
