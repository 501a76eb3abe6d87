#pragma once
// Each task's scene is an MJCF file in its folder, tasks/<task>/<task>.xml, compiled into the
// library (CMakeLists.txt): it includes table_scene.xml and gripper.xml (mjcf_scene.h) and holds
// the objects whose geometry nothing in C++ computes; the task reads back from the compiled
// model what its code needs of them (cube_half_side, objects.h). Objects whose geometry C++
// computes from parameters that the task's expert or success check uses too are generated
// (objects.h) and included by name.
#include <string>

#include "seil/sim/mjcf_scene.h"

namespace seil::tasks {

// The task folders' MJCF files, by file name.
const sim::MjcfFiles& task_mjcf_files();

// The scene whose top-level file is the task folders' `file`, with the `generated` files beside
// the task folders' ones.
sim::SceneMjcf task_scene(const std::string& file, const sim::MjcfFiles& generated = {});

}  // namespace seil::tasks
