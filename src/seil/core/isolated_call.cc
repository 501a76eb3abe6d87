#include "seil/core/isolated_call.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>

#include "seil/core/error.h"

namespace seil {
namespace {

// The child's answer: 'E' and a seil::Error's message, 'X' and another exception's, or nothing
// when fn returned.
void write_all(int fd, const std::string& bytes) {
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the parent is gone: nobody to tell
    done += static_cast<std::size_t>(n);
  }
}

std::string read_all(int fd) {
  std::string bytes;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return bytes;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
}

[[noreturn]] void run_child(int fd, const std::function<void()>& fn) {
  int code = 0;
  try {
    fn();
  } catch (const Error& e) {
    write_all(fd, std::string("E") + e.what());
    code = 1;
  } catch (const std::exception& e) {
    write_all(fd, std::string("X") + e.what());
    code = 1;
  } catch (...) {
    write_all(fd, "Xan exception that is not a std::exception");
    code = 1;
  }
  // No exit handlers or static destructors: they belong to the parent's state, copied here.
  ::_exit(code);
}

}  // namespace

void call_isolated(const std::string& what, const std::function<void()>& fn) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(what + " cannot start: no pipe: " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(what + " cannot start: no child process: " + std::strerror(error));
  }
  if (pid == 0) {
    ::close(fds[0]);
    run_child(fds[1], fn);
  }
  ::close(fds[1]);
  const std::string answer = read_all(fds[0]);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(what + " lost its child process: " + std::strerror(errno));
  }
  if (!answer.empty() && answer[0] == 'E') throw Error(answer.substr(1));
  if (!answer.empty()) throw Error(what + " failed: " + answer.substr(1));
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    const char* name = ::strsignal(signal);
    throw Error(what + " crashed (signal " + std::to_string(signal) + ", " + (name ? name : "unknown") + ")");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    throw Error(what + " stopped with exit code " + std::to_string(WEXITSTATUS(status)));
  }
}

}  // namespace seil
