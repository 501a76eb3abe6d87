#pragma once
// The one list of tasks: the command line finds tasks here by name.
#include <memory>
#include <string>
#include <vector>

#include "seil/tasks/task.h"

namespace seil::tasks {

std::vector<std::string> task_names();
// Throws seil::Error naming the unknown task and the known ones.
std::unique_ptr<Task> make_task(const std::string& name);

}  // namespace seil::tasks
