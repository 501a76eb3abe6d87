#include "seil/data/file_checksum.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <string_view>
#include <utility>
#include <vector>

#include "seil/core/atomic_file.h"

namespace seil::data {
namespace {

constexpr std::string_view kHdf5Signature("\x89HDF\r\n\x1a\n", 8);

std::string render_block(std::uint32_t crc, std::uint64_t size) {
  char text[128];
  const int n =
      std::snprintf(text, sizeof text, "%scrc32 %08" PRIx32 "\nsize %" PRIu64 "\n", kChecksumFirstLine, crc, size);
  std::string block(text, static_cast<std::size_t>(n));
  block.resize(kChecksumBlockBytes, '\0');
  return block;
}

// Closes the descriptor on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Exactly `size` bytes at `offset`, or an error naming the file.
void read_at(const std::string& path, int fd, char* out, std::size_t size, std::uint64_t offset) {
  while (size > 0) {
    const ssize_t got = ::pread(fd, out, size, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw system_error(path, "read", errno);
    if (got == 0) throw file_error(path, "", "ended while it was being read (changed meanwhile?)");
    out += got;
    size -= static_cast<std::size_t>(got);
    offset += static_cast<std::uint64_t>(got);
  }
}

// CRC-32 of bytes kChecksumBlockBytes..size.
std::uint32_t crc_after_block(const std::string& path, int fd, std::uint64_t size) {
  // 64 KiB: below malloc's mmap threshold, so a check costs no fresh zeroed pages per call.
  std::vector<char> chunk(std::min<std::uint64_t>(size, std::uint64_t{1} << 16));
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::uint64_t at = kChecksumBlockBytes; at < size;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk.size(), size - at));
    read_at(path, fd, chunk.data(), n, at);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(chunk.data()), static_cast<uInt>(n));
    at += n;
  }
  return static_cast<std::uint32_t>(crc);
}

struct Stamp {
  dev_t dev;
  ino_t ino;
  off_t size;
  std::int64_t mtime_ns;
  bool operator==(const Stamp& o) const {
    return dev == o.dev && ino == o.ino && size == o.size && mtime_ns == o.mtime_ns;
  }
};

Stamp stamp_of(const struct stat& st) {
  return {st.st_dev, st.st_ino, st.st_size,
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

// Files verified in this process. Python's dataset and `seil train` reopen a file once per
// episode or stage; the whole-file read is done once. Only a file last modified over a second
// before its check is remembered: the kernel stamps modifications with a clock of a few
// milliseconds' resolution, so a file rewritten right after its check could keep its stamp.
std::mutex verified_mutex;
std::map<std::string, Stamp> verified;

}  // namespace

void write_file_checksum(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDWR | O_CLOEXEC));
  if (fd.get() < 0) throw system_error(path, "open", errno);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw system_error(path, "stat", errno);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size < kChecksumBlockBytes) throw file_error(path, "", "shorter than its user block");
  const std::string block = render_block(crc_after_block(path, fd.get(), size), size);
  for (std::size_t done = 0; done < block.size();) {
    const ssize_t n = ::pwrite(fd.get(), block.data() + done, block.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw system_error(path, "write its checksum", errno);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd.get()) != 0) throw system_error(path, "flush to disk", errno);
  if (::close(fd.release()) != 0) throw system_error(path, "close", errno);
}

FileChecksum verify_file_checksum(const std::string& path) {
  const auto now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  struct stat st {};
  if (fd.get() < 0 || ::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode)) return FileChecksum::kUnreadable;
  const Stamp stamp = stamp_of(st);
  {
    std::lock_guard<std::mutex> lock(verified_mutex);
    const auto it = verified.find(path);
    if (it != verified.end() && it->second == stamp) return FileChecksum::kVerified;
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  std::string block(kChecksumBlockBytes, '\0');
  if (size < kHdf5Signature.size()) return FileChecksum::kAbsent;  // HDF5 says what it is not
  read_at(path, fd.get(), block.data(), std::min<std::uint64_t>(size, kChecksumBlockBytes), 0);
  if (std::string_view(block).substr(0, kHdf5Signature.size()) == kHdf5Signature) return FileChecksum::kAbsent;
  std::uint32_t crc = 0;
  std::uint64_t recorded = 0;
  const bool parsed = size >= kChecksumBlockBytes && block.rfind(kChecksumFirstLine, 0) == 0 &&
                      std::sscanf(block.c_str() + std::strlen(kChecksumFirstLine),
                                  "crc32 %8" SCNx32 "\nsize %" SCNu64 "\n", &crc, &recorded) == 2 &&
                      render_block(crc, recorded) == block;
  if (!parsed) {
    // HDF5 would find its signature after the block and decode the file unchecked.
    std::string signature(kHdf5Signature.size(), '\0');
    if (size >= kChecksumBlockBytes + signature.size()) {
      read_at(path, fd.get(), signature.data(), signature.size(), kChecksumBlockBytes);
    }
    if (signature != kHdf5Signature) return FileChecksum::kAbsent;  // not seil's: HDF5 says what it is
    throw file_error(path, "", "its checksum block (the first 512 bytes) is damaged");
  }
  if (recorded != size) {
    throw file_error(path, "",
                     "is " + std::to_string(size) + " bytes, but " + std::to_string(recorded) + " were written" +
                         (size < recorded ? " (truncated)" : " (extended or damaged)"));
  }
  const std::uint32_t actual = crc_after_block(path, fd.get(), size);
  if (actual != crc) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "damaged: the CRC-32 of its bytes is %08" PRIx32 ", it was written with %08" PRIx32, actual, crc);
    throw file_error(path, "", text);
  }
  if (stamp.mtime_ns < now_ns - 1000000000) {
    std::lock_guard<std::mutex> lock(verified_mutex);
    verified[path] = stamp;
  }
  return FileChecksum::kVerified;
}

}  // namespace seil::data
