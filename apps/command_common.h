#pragma once
// What every sub-command shares: its output folder, config.json / summary.json, progress
// timing and a clean stop on Ctrl-C (no half-written file left posing as complete).
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/types.h>

#include "seil/data/json_file.h"  // write_json, for every command's config.json and summary.json


namespace seil::app {

// Creates DIR (and parents); throws seil::Error if it cannot, or if it is a file.
void prepare_out_dir(const std::string& dir);


// SIGINT / SIGTERM set a flag instead of killing the process; long loops call
// throw_if_interrupted() between units of work, so destructors clean partial files up. A
// second signal stops the process at once, killing the children it tracks (files are
// written under temporary names and renamed, so none is left half-written as complete).
void install_interrupt_handler();
bool interrupt_requested();
void throw_if_interrupted();
// The child processes a forced stop kills (start_process and poll_child / wait_child keep
// this list).
void track_child(pid_t pid);
void untrack_child(pid_t pid);

class Stopwatch {
 public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace seil::app
