#pragma once
// A scene's MJCF: a task's scene file (tasks/<task>/<task>.xml) includes table_scene.xml (the
// physics settings, table and light, beside this file) and gripper.xml (generated from the
// gripper's geometry), then adds the task's objects, of which those whose geometry C++ computes
// are generated files it includes too. Every file is compiled into the library. MuJoCo 2.2.2
// has no load-from-string, so the text goes through an in-memory virtual file system.
#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "seil/sim/mjcf_include.h"

namespace seil::sim {

// `file`, the top-level file, and the files it may include beside table_scene.xml and
// gripper.xml.
struct SceneMjcf {
  std::string file;
  MjcfFiles files;
};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// The whole scene's MJCF text, self-contained (every include expanded), with the gripper at
// start_pose(). Throws seil::Error naming the file for a missing file or a malformed include.
std::string scene_xml(const SceneMjcf& scene);

// Compiles MJCF text; throws seil::Error with MuJoCo's message on failure.
ModelPtr compile_mjcf(const std::string& xml);

// Formats numbers for MJCF attributes with round-trip precision.
std::string mjcf_numbers(std::initializer_list<double> values);

// A file for <include> that adds `bodies` (MJCF <body> elements) to the world body.
std::string mjcf_worldbody_file(const std::string& bodies);

}  // namespace seil::sim
