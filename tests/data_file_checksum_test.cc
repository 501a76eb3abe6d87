// The whole-file checksum in a demonstration file's user block: its layout, what it catches,
// what it lets through unchecked, and when a verified file is read again.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "seil/data/file_checksum.h"
#include "seil/data/h5_handles.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

std::string tmp_path(const std::string& name) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "data_file_checksum";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// An HDF5 file with a 512-byte user block and one dataset, checksummed as DemoWriter does.
std::string sealed_file(const std::string& name) {
  const std::string path = tmp_path(name);
  {
    const data::h5::Node file = data::h5::create_file(path, data::kChecksumBlockBytes);
    std::vector<double> values(1000);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.25 * static_cast<double>(i);
    data::h5::write_dataset(file, "values", {1000}, values);
  }
  data::write_file_checksum(path);
  return path;
}

// Runs verify and returns its error message ("" if it accepted the file).
std::string refusal(const std::string& path) {
  try {
    data::verify_file_checksum(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void set_mtime_seconds_ago(const std::string& path, int seconds) {
  const auto when = fs::file_time_type::clock::now() - std::chrono::seconds(seconds);
  fs::last_write_time(path, when);
}

TEST(FileChecksum, TheBlockIsTextBeforeHdf5sSignature) {
  const std::string path = sealed_file("layout.h5");
  const std::string bytes = bytes_of(path);
  ASSERT_GT(bytes.size(), 600u);
  const std::string size_line = "size " + std::to_string(bytes.size()) + "\n";
  EXPECT_EQ(bytes.substr(0, 41), "seil demonstration file checksum 1\ncrc32 ");
  EXPECT_EQ(bytes.substr(49, size_line.size()), "\n" + size_line.substr(0, size_line.size() - 1));
  for (std::size_t i = 49 + size_line.size() + 1; i < 512; ++i) ASSERT_EQ(bytes[i], '\0') << "byte " << i;
  EXPECT_EQ(bytes.substr(512, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  EXPECT_EQ(data::verify_file_checksum(path), data::FileChecksum::kVerified);
  // HDF5 skips the block: the file opens and its dataset reads.
  const data::h5::Node file = data::h5::open_file(path);
  EXPECT_EQ(data::h5::Dataset(file, "values").read<double>()[999], 249.75);
}

TEST(FileChecksum, AFlippedByteAnywhereAfterTheBlockIsRefused) {
  const std::string good = bytes_of(sealed_file("flip_source.h5"));
  for (const std::size_t at : {std::size_t{512}, std::size_t{520}, good.size() / 2, good.size() - 1}) {
    std::string bytes = good;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
    const std::string path = tmp_path("flipped.h5");
    write_bytes(path, bytes);
    const std::string message = refusal(path);
    EXPECT_EQ(message.rfind(path + ": damaged: the CRC-32 of its bytes is ", 0), 0u)
        << "byte " << at << ": " << message;
    EXPECT_NE(message.find(", it was written with "), std::string::npos) << message;
  }
}

TEST(FileChecksum, ATruncatedOrExtendedFileIsRefusedWithBothSizes) {
  const std::string good = bytes_of(sealed_file("size_source.h5"));
  const std::string path = tmp_path("resized.h5");
  write_bytes(path, good.substr(0, good.size() - 1));
  EXPECT_EQ(refusal(path), path + ": is " + std::to_string(good.size() - 1) + " bytes, but " +
                               std::to_string(good.size()) + " were written (truncated)");
  write_bytes(path, good + "x");
  EXPECT_EQ(refusal(path), path + ": is " + std::to_string(good.size() + 1) + " bytes, but " +
                               std::to_string(good.size()) + " were written (extended or damaged)");
}

TEST(FileChecksum, ADamagedBlockIsRefusedNotReadUnchecked) {
  const std::string good = bytes_of(sealed_file("block_source.h5"));
  const std::string path = tmp_path("damaged_block.h5");
  // The first line, the field name, and a padding byte: the file would otherwise look like one
  // written before checksums and reach HDF5 unchecked.
  for (const std::size_t at : {std::size_t{0}, std::size_t{36}, std::size_t{300}}) {
    std::string bytes = good;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x01);
    write_bytes(path, bytes);
    EXPECT_EQ(refusal(path), path + ": its checksum block (the first 512 bytes) is damaged") << "byte " << at;
  }
  std::string bytes = good;  // a digit of the CRC itself: parsed, and disagrees with the bytes
  bytes[41] = bytes[41] == '0' ? '1' : '0';
  write_bytes(path, bytes);
  EXPECT_EQ(refusal(path).rfind(path + ": damaged: the CRC-32", 0), 0u) << refusal(path);
}

TEST(FileChecksum, FilesWithoutABlockAreLeftToHdf5) {
  const std::string old_format = tmp_path("no_block.h5");
  data::h5::create_group(data::h5::create_file(old_format), "data");
  EXPECT_EQ(data::verify_file_checksum(old_format), data::FileChecksum::kAbsent);
  const std::string text = tmp_path("text.h5");
  write_bytes(text, std::string(2000, 'a'));
  EXPECT_EQ(data::verify_file_checksum(text), data::FileChecksum::kAbsent);
  write_bytes(text, "ab");
  EXPECT_EQ(data::verify_file_checksum(text), data::FileChecksum::kAbsent);
  EXPECT_EQ(data::verify_file_checksum(tmp_path("missing.h5")), data::FileChecksum::kUnreadable);
  EXPECT_EQ(data::verify_file_checksum(SEIL_TEST_TMP), data::FileChecksum::kUnreadable);  // a directory
}

TEST(FileChecksum, AVerifiedFileIsReadAgainOnlyOnceItChanges) {
  const std::string path = sealed_file("remembered.h5");
  const std::string good = bytes_of(path);
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x01);

  // Modified a moment ago: not remembered, so damage under the same stamp is still seen.
  ASSERT_EQ(data::verify_file_checksum(path), data::FileChecksum::kVerified);
  const auto fresh = fs::last_write_time(path);
  write_bytes(path, flipped);
  fs::last_write_time(path, fresh);
  EXPECT_NE(refusal(path), "") << "a file checked within a second of its modification was remembered";

  // Modified long ago: remembered; any later write changes the stamp and is read again.
  write_bytes(path, good);
  set_mtime_seconds_ago(path, 10);
  ASSERT_EQ(data::verify_file_checksum(path), data::FileChecksum::kVerified);
  write_bytes(path, flipped);
  EXPECT_NE(refusal(path), "") << "a file written after its check was not read again";
}

}  // namespace
}  // namespace seil
