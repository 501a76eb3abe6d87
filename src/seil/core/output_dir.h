#pragma once
#include <string>

namespace seil {

// Creates DIR (and parents) for a command's output; throws seil::Error if it cannot, or if
// DIR is a file.
void prepare_out_dir(const std::string& dir);

// DIR held by this process, so that a second seil process pointed at the same folder is refused
// instead of interleaving its writes with this one's. The lock is an flock() on DIR/seil.lock:
// the kernel drops it when the process ends, however it ends (SIGKILL, a crash), so a lock left
// by a killed process is simply taken over by the next one. The file keeps the holder's pid and
// command for the refusal's message; it stays in the folder afterwards and means nothing then.
class OutDirLock {
 public:
  OutDirLock() = default;
  ~OutDirLock();
  OutDirLock(OutDirLock&& other) noexcept;
  OutDirLock& operator=(OutDirLock&& other) noexcept;
  OutDirLock(const OutDirLock&) = delete;
  OutDirLock& operator=(const OutDirLock&) = delete;

  bool held() const { return fd_ >= 0; }

 private:
  friend OutDirLock lock_out_dir(const std::string& dir, const std::string& command);
  int fd_ = -1;
};

// Creates DIR as prepare_out_dir() does and locks it for `command` ("seil train"). Throws
// seil::Error "DIR: in use by pid N (seil train) ..." while another live process holds it.
[[nodiscard]] OutDirLock lock_out_dir(const std::string& dir, const std::string& command);

}  // namespace seil
