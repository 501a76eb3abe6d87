#include "seil/core/output_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <utility>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"

namespace seil {

void prepare_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir + ": --out exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
}

namespace {

// What the lock file says of its holder: "pid 1234 (seil train)".
std::string holder_of(int fd) {
  std::string holder(256, '\0');
  const ssize_t n = ::pread(fd, holder.data(), holder.size(), 0);
  holder.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0')) holder.pop_back();
  return holder.empty() ? std::string("another seil process") : holder;
}

}  // namespace

OutDirLock::~OutDirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing drops the flock
}

OutDirLock::OutDirLock(OutDirLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

OutDirLock& OutDirLock::operator=(OutDirLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

OutDirLock lock_out_dir(const std::string& dir, const std::string& command) {
  prepare_out_dir(dir);
  const std::string path = dir + "/seil.lock";
  // O_CLOEXEC: child processes (an experiment's runs) must not inherit, and so prolong, the lock.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw system_error(path, "create", errno);
  OutDirLock lock;
  lock.fd_ = fd;
  // A holder that is ending (an experiment's run saving its checkpoint on SIGTERM) lets go
  // within a moment: it is waited for, up to kPatience_ms, before the folder is refused.
  constexpr int kPatience_ms = 3000, kPoll_ms = 100;
  for (int waited_ms = 0;; waited_ms += kPoll_ms) {
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) break;
    if (errno != EWOULDBLOCK) throw system_error(path, "lock", errno);
    if (waited_ms >= kPatience_ms)
      throw Error(dir + ": in use by " + holder_of(fd) + ", which holds " + path +
                  "; wait for it to finish, stop it, or choose another folder");
    ::usleep(kPoll_ms * 1000);
  }
  const std::string holder = "pid " + std::to_string(::getpid()) + " (" + command + ")\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
    throw system_error(path, "write", errno);
  }
  return lock;
}

}  // namespace seil
