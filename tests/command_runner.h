#pragma once
// Running the seil program as a user does, from tests: a shell line with its exit status and
// standard error, or a process started in the background to be killed at a chosen moment.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace seil::test {

struct CommandResult {
  int status = -1;  // the exit status, or 128 + the signal that ended it
  std::string err;  // everything it wrote to standard error (and standard output, seil's log)
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline int exit_status_of(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

// Runs `command` with /bin/sh; its output goes to `err_file` and comes back.
inline CommandResult run_shell(const std::string& command, const std::string& err_file) {
  CommandResult r;
  r.status = exit_status_of(std::system(("(" + command + ") >" + err_file + " 2>&1").c_str()));
  r.err = read_text(err_file);
  return r;
}

// Starts `command` with /bin/sh in a process group of its own, output to `log`.
inline pid_t start_shell(const std::string& command, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const std::string line = "exec >" + log + " 2>&1; exec " + command;
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

inline int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return exit_status_of(status);
}

// SIGKILL, as a crash or the kernel's OOM killer would: no handler runs.
inline int kill_now(pid_t pid) {
  kill(pid, SIGKILL);
  return wait_exit(pid);
}

}  // namespace seil::test
