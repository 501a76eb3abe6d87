// `seil upgrade`'s rewriting of demonstration files without a checksum: what it writes, where,
// and what a damaged file leaves behind (nothing), HDF5's crash on one included.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "error_of.h"
#include "seil/data/demo_file.h"
#include "seil/data/demo_upgrade.h"
#include "seil/data/file_checksum.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

const std::string kOldFile = SEIL_FUZZ_CORPUS "/demo_file/block_in_bowl_32px.h5";  // seil's, before checksums

std::string tmp_path(const std::string& name) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "data_demo_upgrade";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// What DemoWriter writes of what the unchecked reader sees in `in`.
std::string rewritten_bytes(const std::string& in, const std::string& name) {
  const data::DemoFileContents contents = data::read_demo_file_unchecked(in);
  const std::string path = tmp_path(name);
  data::DemoWriter writer(path, contents.header.env_args, contents.header.limits, contents.model_xml);
  for (const Episode& episode : contents.episodes) writer.add(episode);
  writer.finish();
  return bytes_of(path);
}

TEST(DemoUpgrade, WritesWhatTheFileHeldWithAChecksum) {
  const std::string out = tmp_path("upgraded.h5");
  const data::UpgradeResult result = data::upgrade_demo_file(kOldFile, out);
  EXPECT_FALSE(result.had_checksum);
  EXPECT_TRUE(result.written);
  EXPECT_EQ(result.num_demos, 1);
  EXPECT_EQ(result.total_samples, 29);
  EXPECT_EQ(bytes_of(out), rewritten_bytes(kOldFile, "rewritten.h5"));
  EXPECT_EQ(data::verify_file_checksum(out), data::FileChecksum::kVerified);
  // Every reader takes it; DemoFile.RoundTripsEverything checks that they give back what the
  // writer was given.
  const data::DemoFileHeader header = data::read_demo_header(out);
  EXPECT_TRUE(header.checksum_verified);
  const data::DemoFileContents before = data::read_demo_file_unchecked(kOldFile);
  EXPECT_EQ(header.env_args, before.header.env_args);
  EXPECT_EQ(header.seeds, before.header.seeds);
  EXPECT_EQ(data::read_demos(out).at(0).actions.at(28).dx, before.episodes.at(0).actions.at(28).dx);
  EXPECT_EQ(data::read_demo_model_file(out, 0), before.model_xml);
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST(DemoUpgrade, InPlaceReplacesTheFileAndLeavesACheckedOneAlone) {
  const std::string path = tmp_path("in_place.h5");
  fs::copy_file(kOldFile, path, fs::copy_options::overwrite_existing);
  const data::UpgradeResult first = data::upgrade_demo_file(path, path);
  EXPECT_TRUE(first.written);
  EXPECT_EQ(bytes_of(path), rewritten_bytes(kOldFile, "in_place_expected.h5"));

  const std::string upgraded = bytes_of(path);
  const data::UpgradeResult second = data::upgrade_demo_file(path, path);
  EXPECT_TRUE(second.had_checksum);
  EXPECT_FALSE(second.written);
  EXPECT_EQ(second.num_demos, 1);
  EXPECT_EQ(bytes_of(path), upgraded);
}

// A damaged file: its message, as the readers give it; OUT as it was, and no OUT.partial.
TEST(DemoUpgrade, ADamagedFileIsNamedAndLeavesOutAsItWas) {
  const std::string out = tmp_path("kept.h5");
  data::upgrade_demo_file(kOldFile, out);
  const std::string kept = bytes_of(out);
  const std::string damaged = SEIL_FUZZ_CORPUS "/demo_file/damaged_chunk_short.h5";
  EXPECT_EQ(testing::error_of([&] { data::upgrade_demo_file(damaged, out); }),
            damaged +
                ": field 'data/demo_0/obs/cam_left_depth': the chunk at (6, 0, 0): its 315 stored bytes cannot "
                "hold the chunk's 2048 (damaged file?)");
  EXPECT_EQ(bytes_of(out), kept);
  EXPECT_FALSE(fs::exists(out + ".partial"));

  const std::string missing = tmp_path("missing.h5");
  EXPECT_NE(testing::error_of([&] { data::upgrade_demo_file(missing, out); }).find(missing + ": "), std::string::npos);
  // A checksummed file damaged since: refused by its checksum, before a child reads it.
  std::string bytes = kept;
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  const std::string flipped = tmp_path("flipped.h5");
  std::ofstream(flipped, std::ios::binary) << bytes;
  EXPECT_EQ(
      testing::error_of([&] { data::upgrade_demo_file(flipped, out); }).rfind(flipped + ": damaged: the CRC-32", 0),
      0u);
  EXPECT_EQ(bytes_of(out), kept);
}

// HDF5 1.10.8 reads past its own buffer decoding this file's damaged attribute message
// (docs/reliability.md). Where those bytes lie decides the outcome: seil's one-line error
// naming a field, or a crash, which ends the child only. Under AddressSanitizer the child
// reports a SEGV and exits 1 (in the normal build it has answered with the field every time).
TEST(DemoUpgrade, HdfFivesOverReadEndsInOneLineNamingTheFile) {
  const std::string damaged = SEIL_TEST_DATA "/hdf5_damaged_attribute_message.h5";
  const std::string out = tmp_path("from_damaged.h5");
  const std::string message = testing::error_of([&] { data::upgrade_demo_file(damaged, out); });
  EXPECT_EQ(message.rfind(damaged + ": ", 0), 0u) << message;
  const bool named_field = message.rfind(damaged + ": field '", 0) == 0;
  const bool contained = message.rfind(damaged + ": reading the file crashed (signal ", 0) == 0 ||
                         message == damaged + ": reading the file stopped with exit code 1";
  EXPECT_TRUE(named_field || contained) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

}  // namespace
}  // namespace seil
