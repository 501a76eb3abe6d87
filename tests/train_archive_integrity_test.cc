#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "error_of.h"
#include "seil/train/archive_integrity.h"
#include "seil/train/checkpoint.h"

namespace seil {
namespace {

using testing::error_of;

// A 1-step CNN BC checkpoint (fuzz/corpus/checkpoint/): its weights are stored records, some of
// its TorchScript code is deflated.
const std::string kCheckpoint = SEIL_FUZZ_CORPUS "/checkpoint/cnn_bc_32px.ckpt";

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string write(const std::string& name, const std::string& bytes) {
  std::filesystem::create_directories(SEIL_TEST_TMP);
  const std::string path = std::string(SEIL_TEST_TMP) + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

unsigned le16(const std::string& b, std::size_t at) {
  return static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1]) << 8;
}

// Where the bytes of record NAME begin: its local header (which precedes the central
// directory, so its name is the first occurrence) is 30 bytes, then its name and extra field.
std::size_t record_data(const std::string& archive, const std::string& name) {
  const std::size_t header = archive.find(name) - 30;
  return header + 30 + le16(archive, header + 26) + le16(archive, header + 28);
}

std::string damaged(const std::string& message) { return message.substr(0, message.find(" (")); }

TEST(ArchiveIntegrity, ACheckpointSeilWroteIsWhole) {
  EXPECT_EQ(error_of([&] { train::check_archive_records(kCheckpoint, read(kCheckpoint)); }), "no error");
  EXPECT_NO_THROW(train::load_checkpoint(kCheckpoint, torch::kCPU));
}

// libtorch alone loads this file and acts with the changed weight.
TEST(ArchiveIntegrity, OneFlippedByteInTheWeightsIsRefusedNamingTheRecord) {
  std::string bytes = read(kCheckpoint);
  bytes[record_data(bytes, "last.ckpt/data/0") + 10] ^= 0x40;
  const std::string path = write("flipped_weight.ckpt", bytes);
  EXPECT_EQ(
      error_of([&] { train::load_checkpoint(path, torch::kCPU); }),
      path + ": not a seil checkpoint, or damaged (record 'last.ckpt/data/0': its bytes do not match its CRC-32)");
}

TEST(ArchiveIntegrity, AFlippedByteInDeflatedCodeIsRefusedNamingTheRecord) {
  std::string bytes = read(kCheckpoint);
  const std::string record = "last.ckpt/code/__torch__.py";
  bytes[record_data(bytes, record) + 20] ^= 0x01;
  const std::string message = error_of([&] { train::check_archive_records("x.ckpt", bytes); });
  EXPECT_EQ(damaged(message), "x.ckpt: not a seil checkpoint, or damaged") << message;
  EXPECT_NE(message.find("record '" + record + "': "), std::string::npos) << message;
}

TEST(ArchiveIntegrity, TruncatedAndForeignFilesAreRefused) {
  const std::string bytes = read(kCheckpoint);
  EXPECT_EQ(error_of([&] { train::check_archive_records("x.ckpt", bytes.substr(0, bytes.size() / 2)); }),
            "x.ckpt: not a seil checkpoint, or damaged (no zip end-of-directory record)");
  EXPECT_EQ(error_of([&] { train::check_archive_records("x.ckpt", "PK"); }),
            "x.ckpt: not a seil checkpoint, or damaged (too short for a zip archive)");
  EXPECT_EQ(error_of([&] { train::check_archive_records("x.ckpt", std::string(4096, 'a')); }),
            "x.ckpt: not a seil checkpoint, or damaged (no zip end-of-directory record)");
  const std::string path = write("half.ckpt", bytes.substr(0, bytes.size() / 2));
  EXPECT_EQ(damaged(error_of([&] { train::load_checkpoint(path, torch::kCPU); })),
            path + ": not a seil checkpoint, or damaged");
}

// The end record's directory offset (bytes 16-19 of the last 22) moved past the end of the file.
TEST(ArchiveIntegrity, ADirectoryOutsideTheFileIsRefused) {
  std::string bytes = read(kCheckpoint);
  bytes[bytes.size() - 22 + 19] = '\x7f';
  EXPECT_EQ(error_of([&] { train::check_archive_records("x.ckpt", bytes); }),
            "x.ckpt: not a seil checkpoint, or damaged (the central directory lies outside the file)");
}

}  // namespace
}  // namespace seil
