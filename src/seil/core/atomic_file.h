#pragma once
// Files that appear whole or not at all. Bytes go to PATH.partial; commit() flushes them to the
// disk and renames the partial file onto PATH, so that a reader (or a resumed run) finds either
// the earlier PATH or the new one, never half a file, whatever stops the process. A file
// destroyed without commit() (an exception, a failed write) removes PATH.partial and leaves PATH
// as it was. Every failure is a seil::Error naming the file and the system's reason ("No space
// left on device").
#include <cstddef>
#include <string>
#include <string_view>

#include "seil/core/error.h"

namespace seil {

class AtomicFile {
 public:
  // Creates PATH.partial (replacing a stale one left by a killed process).
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view bytes);
  // Writes what a library hands over; false instead of throwing (for C callbacks such as
  // giflib's), with the reason kept for failure_message().
  bool try_write(const void* data, std::size_t size) noexcept;
  // Flushes, closes and renames; afterwards PATH is the new file.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& partial_path() const { return partial_; }
  // "PATH.partial: cannot write: REASON" for the last failed try_write(), or "" if none failed.
  const std::string& failure_message() const { return failure_; }

 private:
  void discard() noexcept;

  std::string path_;
  std::string partial_;
  std::string failure_;
  int fd_ = -1;
  bool committed_ = false;
};

// The whole of `bytes` as PATH, atomically.
void write_file_atomically(const std::string& path, std::string_view bytes);

// Appends one line (`line` and a newline) to a line-per-record file such as metrics.jsonl,
// creating it. All of it or none: after a failed write the file is cut back to its earlier
// length. A torn last line left by a killed process is cut off first, so that the new record
// starts a line of its own instead of gluing itself to half of an old one.
void append_record(const std::string& path, std::string_view line);

// "PATH: cannot WHAT: REASON", REASON being strerror(errno_value).
Error system_error(const std::string& path, const std::string& what, int errno_value);

}  // namespace seil
