#include "seil/experiment/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"

namespace seil::experiment {

std::string self_executable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw Error(std::string("cannot find the seil executable: ") + std::strerror(errno));
  return std::string(buf, static_cast<std::size_t>(n));
}

pid_t start_process(const std::vector<std::string>& argv, const std::string& log_path,
                    const std::vector<std::string>& env) {
  const int fd = log_path.empty() ? -1 : open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (!log_path.empty() && fd < 0) throw Error(log_path + ": cannot open the log: " + std::strerror(errno));
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    if (fd >= 0) close(fd);
    throw Error(std::string("cannot start a process: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Its own process group, so a Ctrl-C at the terminal reaches only this process, which
    // passes exactly one SIGTERM on (two would force the child to stop at once); and a
    // SIGTERM should this process die, so no run trains on orphaned.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // died before prctl took effect
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    execv(args[0], args.data());
    _exit(127);
  }
  if (fd >= 0) close(fd);
  track_child(pid);
  return pid;
}

int wait_child(pid_t pid) {
  int status = 0;
  pid_t done;
  do {
    done = waitpid(pid, &status, 0);
  } while (done < 0 && errno == EINTR);
  if (done < 0)
    throw Error(std::string("cannot wait for process ") + std::to_string(pid) + ": " + std::strerror(errno));
  untrack_child(pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

pid_t poll_child(int* exit_code) {
  int status = 0;
  pid_t pid;
  do {
    pid = waitpid(-1, &status, WNOHANG);
  } while (pid < 0 && errno == EINTR);
  if (pid > 0) {
    untrack_child(pid);
    *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  return pid;
}

}  // namespace seil::experiment
