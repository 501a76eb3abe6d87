#pragma once
// Other seil processes started by this one (`seil experiment` runs each training in its own
// process, so runs go in parallel and a crash or interruption stays inside its run).
#include <sys/types.h>

#include <string>
#include <vector>

namespace seil::experiment {

// The path of the running executable (/proc/self/exe).
std::string self_executable();

// Starts `argv` (argv[0] the program) with stdout and stderr appended to `log_path` (an empty
// path: this process's own), with `env` ("NAME=VALUE") added to its environment; throws
// seil::Error if it cannot.
pid_t start_process(const std::vector<std::string>& argv, const std::string& log_path,
                    const std::vector<std::string>& env = {});

// Waits for child `pid` to end: its exit code (128 + signal when killed).
int wait_child(pid_t pid);

// A child that has ended: its pid, with *exit_code set (128 + signal when killed); 0 when
// none has ended yet, -1 when there are no children. Does not block.
pid_t poll_child(int* exit_code);

}  // namespace seil::experiment
