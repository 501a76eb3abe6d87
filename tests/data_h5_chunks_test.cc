// Chunked datasets decoded by seil (data/h5_chunks.h): the values of every chunk, edge chunks
// and unwritten ones included, and the chunks HDF5 1.10.8 would read past its buffer on.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "error_of.h"
#include "seil/data/h5_chunks.h"
#include "seil/data/h5_handles.h"

namespace seil {
namespace {

namespace h5 = data::h5;
using testing::error_of;

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(SEIL_TEST_TMP) / "h5_chunks";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<std::uint16_t> counting(std::size_t n) {
  std::vector<std::uint16_t> v(n);
  std::iota(v.begin(), v.end(), std::uint16_t{1000});
  return v;
}

TEST(H5Chunks, ShuffledDeflatedChunksWithEdgesReadBackExactly) {
  const std::string path = temp_path("edges.h5");
  const std::vector<std::uint16_t> values = counting(5 * 7);
  {
    const h5::Node file = h5::create_file(path);
    h5::DatasetOptions options;
    options.chunk_dims = {2, 3};  // 3 x 3 chunks, the last row and column only partly inside
    options.deflate_level = 4;
    options.shuffle = true;
    h5::write_dataset(file, "depth", {5, 7}, values, options);
    h5::write_dataset_raw(file, "big_endian", {5, 7}, H5T_STD_U16BE, H5T_NATIVE_UINT16, values.data(), options);
  }
  const h5::Node file = h5::open_file(path);
  const h5::Dataset depth(file, "depth");
  std::vector<std::uint16_t> direct(values.size());
  h5::Handle type(H5Dget_type(depth.id()));
  ASSERT_TRUE(h5::read_chunked(depth.id(), depth.shape(), type.get(), direct.data(), path, "depth"));
  EXPECT_EQ(direct, values);
  EXPECT_EQ(depth.read<std::uint16_t>(), values);
  const std::vector<float> as_float = depth.read<float>();
  EXPECT_EQ(as_float, std::vector<float>(values.begin(), values.end()));
  const std::vector<std::uint8_t> bytes = depth.read_bytes();
  ASSERT_EQ(bytes.size(), values.size() * 2);
  EXPECT_EQ(bytes[2] | (bytes[3] << 8), values[1]);  // little-endian, as stored
  // Another byte order is converted, as H5Dread would.
  EXPECT_EQ(h5::Dataset(file, "big_endian").read<std::uint16_t>(), values);
}

TEST(H5Chunks, UnwrittenChunksHoldTheFillValueAndContiguousDatasetsAreLeftToHdf5) {
  const std::string path = temp_path("fill.h5");
  {
    h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    const hsize_t dims[2] = {4, 4}, chunk[2] = {2, 2};
    h5::Handle space(H5Screate_simple(2, dims, nullptr));
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 2, chunk);
    H5Pset_deflate(dcpl.get(), 1);
    const std::uint16_t fill = 7;
    H5Pset_fill_value(dcpl.get(), H5T_NATIVE_UINT16, &fill);
    h5::Handle ds(H5Dcreate2(file.get(), "partial", H5T_STD_U16LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    // Only the top-left chunk is written.
    const hsize_t start[2] = {0, 0};
    h5::Handle memory(H5Screate_simple(2, chunk, nullptr));
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, chunk, nullptr);
    const std::uint16_t four[4] = {1, 2, 3, 4};
    ASSERT_GE(H5Dwrite(ds.get(), H5T_NATIVE_UINT16, memory.get(), space.get(), H5P_DEFAULT, four), 0);
    const std::vector<std::uint16_t> plain = counting(3);
    h5::Handle line(H5Screate_simple(1, std::vector<hsize_t>{3}.data(), nullptr));
    h5::Handle contiguous(
        H5Dcreate2(file.get(), "plain", H5T_STD_U16LE, line.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(contiguous.get(), H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, plain.data());
  }
  const h5::Node file = h5::open_file(path);
  EXPECT_EQ(h5::Dataset(file, "partial").read<std::uint16_t>(),
            (std::vector<std::uint16_t>{1, 2, 7, 7, 3, 4, 7, 7, 7, 7, 7, 7, 7, 7, 7, 7}));
  const h5::Dataset plain(file, "plain");
  std::vector<std::uint16_t> untouched(3, 0);
  h5::Handle type(H5Dget_type(plain.id()));
  EXPECT_FALSE(h5::read_chunked(plain.id(), plain.shape(), type.get(), untouched.data(), path, "plain"));
  EXPECT_EQ(untouched, std::vector<std::uint16_t>(3, 0));
  EXPECT_EQ(plain.read<std::uint16_t>(), counting(3));
}

// A 32 x 32 uint16 chunk (2048 bytes) stored as what raw_chunk holds, with the filter mask given.
std::string file_with_raw_chunk(const std::string& name, const std::vector<unsigned char>& raw_chunk, unsigned mask) {
  const std::string path = temp_path(name);
  h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  const hsize_t dims[3] = {2, 32, 32}, chunk[3] = {1, 32, 32};
  h5::Handle space(H5Screate_simple(3, dims, nullptr));
  h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_chunk(dcpl.get(), 3, chunk);
  H5Pset_shuffle(dcpl.get());
  H5Pset_deflate(dcpl.get(), 4);
  h5::Handle ds(H5Dcreate2(file.get(), "depth", H5T_STD_U16LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  const std::vector<std::uint16_t> values = counting(2 * 32 * 32);
  EXPECT_GE(H5Dwrite(ds.get(), H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  const hsize_t second[3] = {1, 0, 0};
  EXPECT_GE(H5Dwrite_chunk(ds.get(), H5P_DEFAULT, mask, second, raw_chunk.size(), raw_chunk.data()), 0);
  return path;
}

std::vector<unsigned char> deflated(std::size_t bytes) {
  std::vector<unsigned char> plain(bytes, 0x5a), out(compressBound(bytes));
  uLongf size = out.size();
  EXPECT_EQ(compress2(out.data(), &size, plain.data(), plain.size(), 4), Z_OK);
  out.resize(size);
  return out;
}

TEST(H5Chunks, AChunkThatDecodesShortIsAnErrorNamingTheChunk) {
  // HDF5 1.10.8 copies the chunk's 2048 bytes out of the 315 its deflate filter returned (fuzz/demo_file).
  const std::string path = file_with_raw_chunk("short.h5", deflated(315), 0);
  const h5::Node file = h5::open_file(path);
  EXPECT_EQ(
      error_of([&] { h5::Dataset(file, "depth").read<std::uint16_t>(); }),
      path + ": field 'depth': the chunk at (1, 0, 0) decodes to 315 bytes, not the chunk's 2048 (damaged file?)");
}

TEST(H5Chunks, AChunkMarkedUnfilteredMustHoldTheWholeChunk) {
  // Bits 0 and 1 of the mask: shuffle and deflate were skipped, so the 100 stored bytes are the chunk.
  const std::string path = file_with_raw_chunk("unfiltered.h5", std::vector<unsigned char>(100, 1), 3);
  const h5::Node file = h5::open_file(path);
  EXPECT_EQ(error_of([&] { h5::Dataset(file, "depth").read<std::uint16_t>(); }),
            path +
                ": field 'depth': the chunk at (1, 0, 0): its 100 stored bytes cannot hold the chunk's 2048 (damaged "
                "file?)");
  // Skipped filters are legitimate where the chunk is whole (deflate is optional, and does not always shrink).
  std::vector<unsigned char> whole(2048);
  for (std::size_t i = 0; i < whole.size(); ++i) whole[i] = static_cast<unsigned char>(i % 2 == 0 ? i / 2 % 256 : 0);
  const std::string ok = file_with_raw_chunk("skipped.h5", whole, 3);
  const std::vector<std::uint16_t> read = h5::Dataset(h5::open_file(ok), "depth").read<std::uint16_t>();
  EXPECT_EQ(read[1024 + 3], 3);
  EXPECT_EQ(read[1024 + 300], 300 % 256);
}

// A damaged chunk shape can claim up to 4 GiB per chunk; deflate expands at most 1032-fold, so
// the stored bytes bound what is allocated.
TEST(H5Chunks, AChunkLargerThanItsStoredBytesCanInflateToIsRefusedBeforeAllocating) {
  const std::string path = temp_path("claims_too_much.h5");
  {
    h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    const hsize_t dims[3] = {1, 256, 256};
    h5::Handle space(H5Screate_simple(3, dims, nullptr));
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 3, dims);
    H5Pset_deflate(dcpl.get(), 4);
    h5::Handle ds(H5Dcreate2(file.get(), "depth", H5T_STD_U16LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    const hsize_t first[3] = {0, 0, 0};
    const std::vector<unsigned char> stream = deflated(100);  // about 12 bytes for 131072
    ASSERT_GE(H5Dwrite_chunk(ds.get(), H5P_DEFAULT, 0, first, stream.size(), stream.data()), 0);
  }
  const std::string message = error_of([&] { h5::Dataset(h5::open_file(path), "depth").read<std::uint16_t>(); });
  EXPECT_EQ(message.rfind(path + ": field 'depth': the chunk at (0, 0, 0): its ", 0), 0u) << message;
  EXPECT_NE(message.find(" stored bytes cannot hold the chunk's 131072 (damaged file?)"), std::string::npos) << message;
}

TEST(H5Chunks, ADamagedDeflateStreamIsAnError) {
  std::vector<unsigned char> stream = deflated(2048);
  stream[stream.size() / 2] ^= 0xff;
  stream.resize(stream.size() - 2);
  const std::string path = file_with_raw_chunk("damaged.h5", stream, 0);
  const std::string message = error_of([&] { h5::Dataset(h5::open_file(path), "depth").read<std::uint16_t>(); });
  EXPECT_NE(message.find(path + ": field 'depth': the chunk at (1, 0, 0): its deflate stream "), std::string::npos)
      << message;
}

}  // namespace
}  // namespace seil
