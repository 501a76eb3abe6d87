#include "seil/train/archive_integrity.h"

#include <zlib.h>

#include <cstdint>
#include <vector>

#include "seil/core/error.h"

namespace seil::train {
namespace {

// The zip format's little-endian fields (APPNOTE.TXT, sections 4.3.7 to 4.3.16).
constexpr std::uint32_t kLocalHeader = 0x04034b50;
constexpr std::uint32_t kCentralHeader = 0x02014b50;
constexpr std::uint32_t kEndOfDirectory = 0x06054b50;
constexpr std::uint32_t kZip64EndOfDirectory = 0x06064b50;
constexpr std::uint32_t kZip64Locator = 0x07064b50;
constexpr std::uint16_t kZip64Extra = 0x0001;
constexpr std::uint16_t kStored = 0;
constexpr std::uint16_t kDeflated = 8;

class Reader {
 public:
  Reader(const std::string& file, std::string_view bytes) : file_(file), bytes_(bytes) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw Error(file_ + ": not a seil checkpoint, or damaged (" + why + ")");
  }
  bool fits(std::uint64_t offset, std::uint64_t size) const {
    return offset <= bytes_.size() && size <= bytes_.size() - offset;
  }
  std::string_view span(std::uint64_t offset, std::uint64_t size, const std::string& what) const {
    if (!fits(offset, size)) fail(what + " lies outside the file");
    return bytes_.substr(offset, size);
  }
  std::uint64_t le(std::uint64_t offset, int width, const std::string& what) const {
    const std::string_view b = span(offset, width, what);
    std::uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(b[i]);
    return v;
  }
  std::size_t size() const { return bytes_.size(); }

 private:
  const std::string& file_;
  std::string_view bytes_;
};

struct Directory {
  std::uint64_t entries = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
};

Directory find_directory(const Reader& r) {
  // The end record is the last 22 bytes unless the archive has a comment (up to 64 KiB).
  const std::size_t min_end = 22;
  if (r.size() < min_end) r.fail("too short for a zip archive");
  std::size_t end = r.size() - min_end;
  const std::size_t lowest = end > 65535 ? end - 65535 : 0;
  while (r.le(end, 4, "the end record") != kEndOfDirectory) {
    if (end == lowest) r.fail("no zip end-of-directory record");
    --end;
  }
  Directory d{r.le(end + 10, 2, "the end record"), r.le(end + 16, 4, "the end record"),
              r.le(end + 12, 4, "the end record")};
  if (d.entries == 0xffff || d.offset == 0xffffffff || d.size == 0xffffffff) {
    if (end < 20 || r.le(end - 20, 4, "the zip64 locator") != kZip64Locator) r.fail("no zip64 locator");
    const std::uint64_t at = r.le(end - 20 + 8, 8, "the zip64 locator");
    if (r.le(at, 4, "the zip64 end record") != kZip64EndOfDirectory) r.fail("no zip64 end record");
    d = {r.le(at + 32, 8, "the zip64 end record"), r.le(at + 48, 8, "the zip64 end record"),
         r.le(at + 40, 8, "the zip64 end record")};
  }
  r.span(d.offset, d.size, "the central directory");
  return d;
}

// Inflates a raw deflate stream (no zlib header) of a record into exactly SIZE bytes.
bool inflate_record(std::string_view compressed, std::uint64_t size, std::vector<unsigned char>& out) {
  out.assign(size, 0);
  z_stream s{};
  if (inflateInit2(&s, -MAX_WBITS) != Z_OK) return false;
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  s.avail_in = static_cast<uInt>(compressed.size());
  s.next_out = out.data();
  s.avail_out = static_cast<uInt>(size);
  const int status = inflate(&s, Z_FINISH);
  const bool whole = status == Z_STREAM_END && s.total_out == size;
  inflateEnd(&s);
  return whole;
}

}  // namespace

void check_archive_records(const std::string& file, std::string_view bytes) {
  const Reader r(file, bytes);
  const Directory d = find_directory(r);
  std::uint64_t at = d.offset;
  std::vector<unsigned char> inflated;
  for (std::uint64_t i = 0; i < d.entries; ++i) {
    const std::string entry = "central directory entry " + std::to_string(i);
    if (r.le(at, 4, entry) != kCentralHeader) r.fail(entry + ": not a directory entry");
    const auto method = static_cast<std::uint16_t>(r.le(at + 10, 2, entry));
    const auto crc = static_cast<std::uint32_t>(r.le(at + 16, 4, entry));
    std::uint64_t compressed = r.le(at + 20, 4, entry);
    std::uint64_t size = r.le(at + 24, 4, entry);
    const std::uint64_t name_length = r.le(at + 28, 2, entry);
    const std::uint64_t extra_length = r.le(at + 30, 2, entry);
    const std::uint64_t comment_length = r.le(at + 32, 2, entry);
    std::uint64_t local = r.le(at + 42, 4, entry);
    const std::string name(r.span(at + 46, name_length, entry + "'s name"));
    const std::string record = "record '" + name + "'";
    // Values too large for 32 bits are in the zip64 extra field, in this order.
    for (std::uint64_t e = at + 46 + name_length; e + 4 <= at + 46 + name_length + extra_length;) {
      const std::uint64_t id = r.le(e, 2, record), length = r.le(e + 2, 2, record);
      if (id == kZip64Extra) {
        std::uint64_t v = e + 4;
        if (size == 0xffffffff) size = r.le(v, 8, record), v += 8;
        if (compressed == 0xffffffff) compressed = r.le(v, 8, record), v += 8;
        if (local == 0xffffffff) local = r.le(v, 8, record);
      }
      e += 4 + length;
    }
    if (r.le(local, 4, record + "'s header") != kLocalHeader) r.fail(record + ": no local header where it points");
    const std::uint64_t data =
        local + 30 + r.le(local + 26, 2, record + "'s header") + r.le(local + 28, 2, record + "'s header");
    const std::string_view stored = r.span(data, compressed, record);
    std::uint32_t actual = 0;
    if (method == kStored) {
      if (compressed != size) r.fail(record + ": stored, but its two sizes differ");
      actual = static_cast<std::uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(stored.data()), stored.size()));
    } else if (method == kDeflated) {
      // Deflate expands at most 1032-fold: a larger size is a damaged field, not an allocation.
      if (compressed > 0xffffffff || size > compressed * 1032 + 64 || !inflate_record(stored, size, inflated))
        r.fail(record + ": its compressed bytes do not inflate to its size");
      actual = static_cast<std::uint32_t>(crc32_z(0, inflated.data(), inflated.size()));
    } else {
      r.fail(record + ": compression method " + std::to_string(method) + " is not one a torch archive uses");
    }
    if (actual != crc) r.fail(record + ": its bytes do not match its CRC-32");
    at += 46 + name_length + extra_length + comment_length;
  }
}

}  // namespace seil::train
