#include "seil/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace seil {
namespace {

// Writes all of [data, data + size) to fd; false with errno set on failure.
bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// The length of the file's leading complete lines: `size` when it is empty or ends in a
// newline, else the offset just past its last newline. -1 (errno set) if it cannot be read.
off_t complete_lines_length(int fd, off_t size) {
  char buffer[4096];
  off_t end = size;
  while (end > 0) {
    const off_t start = end > static_cast<off_t>(sizeof buffer) ? end - static_cast<off_t>(sizeof buffer) : 0;
    const ssize_t n = ::pread(fd, buffer, static_cast<std::size_t>(end - start), start);
    if (n != end - start) return -1;
    for (ssize_t i = n - 1; i >= 0; --i) {
      if (buffer[i] == '\n') return start + i + 1;
    }
    end = start;
  }
  return 0;
}

}  // namespace

Error system_error(const std::string& path, const std::string& what, int errno_value) {
  return Error(path + ": cannot " + what + ": " + std::strerror(errno_value));
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), partial_(path_ + ".partial") {
  fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw system_error(partial_, "create", errno);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::remove(partial_.c_str());
}

bool AtomicFile::try_write(const void* data, std::size_t size) noexcept {
  if (fd_ < 0) {
    if (failure_.empty()) failure_ = partial_ + ": cannot write: the file is closed";
    return false;
  }
  if (write_all(fd_, static_cast<const char*>(data), size)) return true;
  failure_ = system_error(partial_, "write", errno).what();
  return false;
}

void AtomicFile::write(std::string_view bytes) {
  if (!try_write(bytes.data(), bytes.size())) throw Error(failure_);
}

void AtomicFile::commit() {
  if (committed_) return;
  if (!failure_.empty()) throw Error(failure_);
  if (fd_ < 0) throw Error(partial_ + ": cannot commit: the file is closed");
  // Some filesystems (NFS, quotas) report a full disk only when the data is flushed or closed.
  if (::fsync(fd_) != 0) throw system_error(partial_, "flush to disk", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw system_error(partial_, "close", errno);
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    throw system_error(path_, "rename " + partial_ + " to it", errno);
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

void append_record(const std::string& path, std::string_view line) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw system_error(path, "open for appending", errno);
  const auto fail = [&](const std::string& what, int e) {
    ::close(fd);
    return system_error(path, what, e);
  };
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw fail("read the size of", errno);
  const off_t whole = complete_lines_length(fd, st.st_size);
  if (whole < 0) throw fail("read", errno);
  if (whole != st.st_size && ::ftruncate(fd, whole) != 0) throw fail("cut the torn last line of", errno);
  std::string record(line);
  record += '\n';
  if (!write_all(fd, record.data(), record.size())) {
    const int e = errno;
    // If even this fails, the torn tail is cut off by the next append.
    [[maybe_unused]] const int cut = ::ftruncate(fd, whole);
    throw fail("append to", e);
  }
  if (::close(fd) != 0) throw system_error(path, "close", errno);
}

}  // namespace seil
