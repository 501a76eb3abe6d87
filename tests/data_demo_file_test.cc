#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "error_of.h"
#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/core/error.h"
#include "seil/core/segment.h"
#include "seil/data/demo_file.h"
#include "seil/data/file_checksum.h"
#include "seil/data/h5_handles.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 16;
constexpr int kHeight = 12;
// Quantisation to 1e-4 m is exact to 5e-5 m; the float the reader returns adds up to half
// a float ulp (< 1e-6 m below 6.5 m).
constexpr double kDepthTolerance = 5e-5 + 1e-6;
constexpr float kBeyondRangeM = 7.0f;  // past uint16's 6.5535 m: stored as no return

std::string tmp_path(const std::string& name) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "data_demo_file";
  fs::create_directories(dir);
  return (dir / name).string();
}

CameraFrame make_frame(const std::string& name, int camera, int step) {
  CameraFrame f;
  f.name = name;
  f.K = CameraIntrinsics{kWidth, kHeight, 20.0 + camera, 21.5 - camera, 8.25, 5.75};
  f.X_WC = Eigen::Translation3d(0.4 + 0.1 * camera, -0.2, 0.9) *
           Eigen::AngleAxisd(M_PI - 0.3 * camera, Eigen::Vector3d(1, 0.2 * camera, 0).normalized());
  for (int row = 0; row < kHeight; ++row) {
    for (int col = 0; col < kWidth; ++col) {
      const int i = row * kWidth + col;
      float depth = 0.5f + 0.0137f * row + 0.00913f * col + 0.0071f * step + 0.3f * camera +
                    1e-5f * static_cast<float>((i * 7919) % 97);
      SegmentLabel label = (col < 4) ? kSegmentTable : (row < 3 ? kSegmentGripper : kSegmentObject0 + (i + step) % 3);
      if ((i + step) % 23 == 0) depth = 0.0f, label = kSegmentNone;  // no return
      if (i == 5) depth = kBeyondRangeM;
      f.depth_m.push_back(depth);
      f.segments.push_back(label);
    }
  }
  return f;
}

Episode make_episode(std::uint64_t seed, int steps, bool success, int state_size = 7) {
  Episode e;
  e.seed = seed;
  e.success = success;
  for (int t = 0; t <= steps; ++t) {
    Observation obs;
    obs.robot.pose = Pose{0.45 + 0.01 * t, -0.003 * t, 0.2 - 0.015 * t, 0.1 * t - 0.05 * seed};
    obs.robot.opening = 1.0 - 0.2 * t;
    obs.robot.holding = t % 2 == 1;
    obs.frames = {make_frame("front", 0, t), make_frame("side", 1, t)};
    for (int k = 0; k < state_size; ++k) obs.sim_state.push_back(std::sin(1.0 + k + 10.0 * t + seed) / 3.0);
    e.observations.push_back(std::move(obs));
  }
  for (int t = 0; t < steps; ++t) {
    e.actions.push_back(Action{t % 2 == 0 ? 1.0 : 0.25, 0.0123 - 0.001 * t, -0.02, 0.0071 * t, -0.3 + 0.1 * t});
  }
  return e;
}

nlohmann::json env_args() {
  return {{"env_name", "block_stacking"}, {"env_kwargs", {{"num_objects", 2}}}, {"seil", {{"git", "test"}}}};
}

const ActionLimits kLimits{0.02, 0.39269908169872414};

void write_file(const std::string& path, const std::vector<Episode>& episodes, const std::string& model_xml = "") {
  data::DemoWriter writer(path, env_args(), kLimits, model_xml);
  for (const Episode& e : episodes) writer.add(e);
  writer.finish();
}

void expect_same_frames(const CameraFrame& want, const CameraFrame& got) {
  EXPECT_EQ(got.name, want.name);
  EXPECT_EQ(got.K.width, want.K.width);
  EXPECT_EQ(got.K.height, want.K.height);
  EXPECT_EQ(got.K.fx, want.K.fx);
  EXPECT_EQ(got.K.fy, want.K.fy);
  EXPECT_EQ(got.K.cx, want.K.cx);
  EXPECT_EQ(got.K.cy, want.K.cy);
  EXPECT_EQ(got.X_WC.matrix(), want.X_WC.matrix());
  EXPECT_EQ(got.segments, want.segments);
  ASSERT_EQ(got.depth_m.size(), want.depth_m.size());
  for (std::size_t i = 0; i < want.depth_m.size(); ++i) {
    if (want.depth_m[i] > 6.5535f) {
      EXPECT_EQ(got.depth_m[i], 0.0f) << "pixel " << i;
    } else {
      EXPECT_NEAR(got.depth_m[i], want.depth_m[i], kDepthTolerance) << "pixel " << i;
    }
  }
}

void expect_same_episode(const Episode& want, const Episode& got) {
  EXPECT_EQ(got.seed, want.seed);
  EXPECT_EQ(got.success, want.success);
  ASSERT_EQ(got.actions.size(), want.actions.size());
  for (std::size_t t = 0; t < want.actions.size(); ++t) {
    EXPECT_EQ(got.actions[t].p_open, want.actions[t].p_open);
    EXPECT_EQ(got.actions[t].dx, want.actions[t].dx);
    EXPECT_EQ(got.actions[t].dy, want.actions[t].dy);
    EXPECT_EQ(got.actions[t].dz, want.actions[t].dz);
    EXPECT_EQ(got.actions[t].dyaw, want.actions[t].dyaw);
  }
  ASSERT_EQ(got.observations.size(), want.observations.size());
  for (std::size_t t = 0; t < want.observations.size(); ++t) {
    SCOPED_TRACE("observation " + std::to_string(t));
    const Observation& w = want.observations[t];
    const Observation& g = got.observations[t];
    EXPECT_EQ(g.robot.pose.x, w.robot.pose.x);
    EXPECT_EQ(g.robot.pose.y, w.robot.pose.y);
    EXPECT_EQ(g.robot.pose.z, w.robot.pose.z);
    EXPECT_EQ(g.robot.pose.yaw, w.robot.pose.yaw);
    EXPECT_EQ(g.robot.opening, w.robot.opening);
    EXPECT_EQ(g.robot.holding, w.robot.holding);
    EXPECT_EQ(g.sim_state, w.sim_state);
    ASSERT_EQ(g.frames.size(), w.frames.size());
    for (std::size_t c = 0; c < w.frames.size(); ++c) expect_same_frames(w.frames[c], g.frames[c]);
  }
}

// Every dataset under node, by HDF5 path, with its stored bytes.
void collect_datasets(const data::h5::Node& node, std::map<std::string, std::vector<std::uint8_t>>& out) {
  for (const std::string& name : data::h5::child_names(node)) {
    H5O_info_t info;
    ASSERT_GE(H5Oget_info_by_name(node.id(), name.c_str(), &info, H5P_DEFAULT), 0);
    if (info.type == H5O_TYPE_GROUP) {
      collect_datasets(data::h5::open_group(node, name), out);
    } else {
      const data::h5::Dataset ds(node, name);
      out[ds.field()] = ds.read_bytes();
    }
  }
}

std::map<std::string, std::vector<std::uint8_t>> all_datasets(const std::string& path) {
  std::map<std::string, std::vector<std::uint8_t>> out;
  collect_datasets(data::h5::open_file(path), out);
  return out;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// ---- round trip ----

TEST(DemoFile, RoundTripsEverything) {
  const std::string path = tmp_path("round_trip.h5");
  const std::vector<Episode> episodes = {make_episode(11, 3, true), make_episode(12, 3, false)};
  const std::string model_xml = "<mujoco>" + std::string(100000, ' ') + "</mujoco>";  // past the 64 KiB attribute limit
  write_file(path, episodes, model_xml);

  const data::DemoFileHeader header = data::read_demo_header(path);
  EXPECT_EQ(header.num_demos, 2);
  EXPECT_EQ(header.total_samples, 6);
  EXPECT_EQ(header.env_args["env_name"], "block_stacking");
  EXPECT_EQ(header.env_args["format_version"], data::kDemoFormatVersion);
  EXPECT_EQ(header.env_args["type"], 1);
  EXPECT_EQ(header.env_args["env_kwargs"]["num_objects"], 2);
  EXPECT_EQ(header.env_args["env_kwargs"]["action_limits"]["dpos_m"], kLimits.dpos_m);
  EXPECT_EQ(header.env_args["seil"]["git"], "test");
  EXPECT_EQ(header.seeds, (std::vector<std::uint64_t>{episodes[0].seed, episodes[1].seed}));
  EXPECT_EQ(header.limits.dpos_m, kLimits.dpos_m);
  EXPECT_EQ(header.limits.drot_rad, kLimits.drot_rad);

  const std::vector<Episode> read = data::read_demos(path);
  ASSERT_EQ(read.size(), episodes.size());
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    SCOPED_TRACE("demo " + std::to_string(i));
    expect_same_episode(episodes[i], read[i]);
  }

  ActionLimits limits{1.0, 1.0};
  const Episode second = data::read_demo(path, 1, &limits);
  EXPECT_EQ(limits.dpos_m, kLimits.dpos_m);
  EXPECT_EQ(limits.drot_rad, kLimits.drot_rad);
  expect_same_episode(episodes[1], second);
  EXPECT_EQ(data::read_demo_model_file(path, 0), model_xml);
}

TEST(DemoFile, StoresNormalisedActionsRewardsAndDones) {
  const std::string path = tmp_path("datasets.h5");
  const Episode episode = make_episode(3, 3, true);
  write_file(path, {episode});
  const data::h5::Node file = data::h5::open_file(path);
  const data::h5::Node demo = data::h5::open_group(file, "data/demo_0");

  const auto normalized = data::h5::Dataset(demo, "actions").read<float>();
  ASSERT_EQ(normalized.size(), 15u);
  for (std::size_t t = 0; t < 3; ++t) {
    const NormalizedAction u = normalize(episode.actions[t], kLimits);
    for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(normalized[5 * t + k], u[k]);
  }
  EXPECT_EQ(data::h5::Dataset(demo, "rewards").read<double>(), (std::vector<double>{0, 0, 1}));
  EXPECT_EQ(data::h5::Dataset(demo, "dones").read<std::int64_t>(), (std::vector<std::int64_t>{0, 0, 1}));
  EXPECT_EQ(data::h5::read_attr_string(data::h5::open_group(demo, "obs"), "cameras"), R"(["front","side"])");
  EXPECT_EQ(data::h5::Dataset(data::h5::open_group(demo, "final_obs"), "front_depth").shape(),
            (std::vector<hsize_t>{1, kHeight, kWidth}));
}

TEST(DemoFile, RoundTripsEmptySimStateAndEpisodeWithoutActions) {
  const std::string path = tmp_path("empty_state.h5");
  const std::vector<Episode> episodes = {make_episode(5, 2, true, 0), make_episode(6, 0, false, 0)};
  write_file(path, episodes);
  EXPECT_EQ(data::read_demo_header(path).total_samples, 2);
  const std::vector<Episode> read = data::read_demos(path);
  ASSERT_EQ(read.size(), 2u);
  expect_same_episode(episodes[0], read[0]);
  expect_same_episode(episodes[1], read[1]);
  EXPECT_EQ(data::read_demo_model_file(path, 0), "");
}

TEST(DemoFile, SameEpisodesGiveIdenticalBytes) {
  const std::string a = tmp_path("same_a.h5");
  const std::string b = tmp_path("same_b.h5");
  const std::vector<Episode> episodes = {make_episode(21, 3, true), make_episode(22, 3, true)};
  write_file(a, episodes);
  write_file(b, episodes);
  const auto datasets_a = all_datasets(a);
  const auto datasets_b = all_datasets(b);
  EXPECT_EQ(datasets_a.size(), 2u * (5 + 2 * (3 + 4)) + 2);  // per demo: 5 + obs/final_obs; 2 final states
  EXPECT_EQ(datasets_a, datasets_b);
  // With modification times off nothing else varies either: the files are equal.
  EXPECT_EQ(file_bytes(a), file_bytes(b));
}

// ---- atomic writes ----

TEST(DemoWriter, UnfinishedWriterRemovesPartialAndLeavesPathAlone) {
  const std::string path = tmp_path("unfinished.h5");
  { std::ofstream(path) << "previous contents"; }
  {
    data::DemoWriter writer(path, env_args(), kLimits);
    writer.add(make_episode(1, 3, true));
    EXPECT_TRUE(fs::exists(path + ".partial"));
  }
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_EQ(file_bytes(path), "previous contents");

  fs::remove(path);
  try {
    data::DemoWriter writer(path, env_args(), kLimits);
    writer.add(make_episode(1, 3, true));
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_FALSE(fs::exists(path));
}

TEST(DemoWriter, FinishPublishesAndRejectsMisuse) {
  const std::string path = tmp_path("finish.h5");
  data::DemoWriter writer(path, env_args(), kLimits);
  writer.add(make_episode(1, 2, true));
  writer.finish();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_THROW(writer.add(make_episode(2, 2, true)), Error);
  EXPECT_THROW(writer.finish(), Error);
}

TEST(DemoWriter, RejectsInconsistentEpisodesBeforeWriting) {
  const std::string path = tmp_path("reject.h5");
  data::DemoWriter writer(path, env_args(), kLimits);
  Episode short_obs = make_episode(1, 3, true);
  short_obs.observations.pop_back();
  EXPECT_THROW(writer.add(short_obs), Error);
  Episode moving_camera = make_episode(1, 3, true);
  moving_camera.observations[2].frames[1].X_WC.translate(Eigen::Vector3d(0.01, 0, 0));
  EXPECT_THROW(writer.add(moving_camera), Error);
  Episode bad_state = make_episode(1, 3, true);
  bad_state.observations[1].sim_state.push_back(0.0);
  EXPECT_THROW(writer.add(bad_state), Error);
  // Rejected episodes left nothing behind: the next one is still demo_0.
  writer.add(make_episode(4, 3, true));
  writer.finish();
  EXPECT_EQ(data::read_demo_header(path).num_demos, 1);
  EXPECT_EQ(data::read_demo(path, 0).seed, 4u);
  EXPECT_THROW(data::DemoWriter(tmp_path("x.h5"), {{"env_kwargs", {}}}, kLimits), Error);  // no env_name
}

// ---- bad input ----

// Runs read, expects a one-line seil::Error naming the file and the field.
void expect_bad(const std::function<void()>& read, const std::string& path, const std::string& field,
                const std::string& also = "") {
  try {
    read();
    ADD_FAILURE() << "no error for " << field;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(field), std::string::npos) << message;
    EXPECT_NE(message.find(also), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

void expect_unreadable(const std::string& path, const std::string& field, const std::string& also = "") {
  expect_bad([&] { data::read_demo_header(path); }, path, field, also);
  expect_bad([&] { data::read_demo(path, 0); }, path, field, also);
}

// A good two-demo file at `name`, then edit(file) applied to it.
std::string edited_file(const std::string& name, const std::function<void(const data::h5::Node&)>& edit) {
  const std::string path = tmp_path(name);
  write_file(path, {make_episode(1, 3, true), make_episode(2, 3, true)});
  edit(data::h5::open_file(path, /*writable=*/true));
  data::write_file_checksum(path);  // the edit is the damage under test, not the checksum
  return path;
}

void set_env_args(const data::h5::Node& file, const std::string& text) {
  data::h5::write_attr_string(data::h5::open_group(file, "data"), "env_args", text);
}

void remove_link(const data::h5::Node& file, const std::string& path) {
  ASSERT_GE(H5Ldelete(file.id(), path.c_str(), H5P_DEFAULT), 0);
}

// What the reader of files without a checksum (`seil upgrade`'s) says of PATH. The files
// below carry none: they were seil's before it checksummed whole files, then damaged.
std::string unchecked_read_error(const std::string& path) {
  return testing::error_of([&] { data::read_demo_file_unchecked(path); });
}

// Found by fuzz/demo_file_fuzz: object headers whose stored lengths are damaged (HDF5 asks for
// 200 GB, or 3 GB beyond the end of the file) fail in HDF5 while the header is read; that is
// no wrong object type.
TEST(DemoFileBadInput, DamagedObjectHeadersFoundByFuzzingNameTheObject) {
  const std::string dir = SEIL_FUZZ_CORPUS "/demo_file/";
  const auto message_of = [](const std::string& path) {
    const std::string message = unchecked_read_error(path);
    return message.substr(0, message.find(" (HDF5: "));
  };
  EXPECT_EQ(message_of(dir + "damaged_group_header.h5"),
            dir + "damaged_group_header.h5: field 'data': cannot read the object's header (damaged file?)");
  EXPECT_EQ(message_of(dir + "damaged_dataset_header.h5"),
            dir +
                "damaged_dataset_header.h5: field 'data/demo_0/obs/cam_left_depth': cannot read the object's "
                "header (damaged file?)");
}

// Found by fuzz/demo_file_fuzz: a depth chunk whose deflate stream inflates to 315 of its 2048
// bytes (HDF5 1.10.8 copied all 2048 out of its 315-byte buffer), and a type claiming 4 GB per
// number (HDF5 filled and converted gigabytes for it).
TEST(DemoFileBadInput, DamagedChunksAndTypesFoundByFuzzingNameTheDataset) {
  const std::string dir = SEIL_FUZZ_CORPUS "/demo_file/";
  // Its chunk index says the chunk's filters were skipped, so its 315 stored bytes are the chunk.
  EXPECT_EQ(unchecked_read_error(dir + "damaged_chunk_short.h5"),
            dir +
                "damaged_chunk_short.h5: field 'data/demo_0/obs/cam_left_depth': the chunk at (6, 0, 0): its 315 "
                "stored bytes cannot hold the chunk's 2048 (damaged file?)");
  EXPECT_EQ(unchecked_read_error(dir + "damaged_element_size.h5"),
            dir +
                "damaged_element_size.h5: field 'data/demo_0/obs/holding': its numbers are 4294967041 bytes each, "
                "not 1 to 16 (damaged file?)");
  // A damaged chunk index answering two lookups of one chunk with two sizes: H5Dread_chunk
  // wrote 323 bytes more than the buffer sized by the first.
  EXPECT_EQ(unchecked_read_error(dir + "damaged_chunk_index.h5"),
            dir +
                "damaged_chunk_index.h5: field 'data/demo_0/obs/cam_left_depth': the chunk index disagrees on the "
                "size of the chunk at (0, 0, 0) (damaged file?)");
}

// A damaged dimension of a dataset (found by fuzz/demo_file_fuzz) made the reader ask for a
// vector of 2^62 doubles, and std::length_error ended `seil inspect` as an internal error.
TEST(DemoFileBadInput, AShapeLargerThanItsStorageIsAnErrorNotAnAllocation) {
  const std::string found = SEIL_FUZZ_CORPUS "/demo_file/damaged_dataset_shape.h5";
  EXPECT_EQ(unchecked_read_error(found),
            found + ": field 'data/demo_0/states': its shape (29, 7526751281373773897) overflows (damaged file?)");
  // The same dimension at 10^9: no overflow, but 232 GB from the 16,936 bytes stored.
  std::ifstream in(found, std::ios::binary);
  std::string bytes(std::istreambuf_iterator<char>(in), {});
  const std::uint64_t damaged = 7526751281373773897ULL, large = 1000000000ULL;
  const std::size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&damaged), 8));
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 8, std::string(reinterpret_cast<const char*>(&large), 8));
  const std::string path = tmp_path("shape_claims_too_much.h5");
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(unchecked_read_error(path),
            path +
                ": field 'data/demo_0/states': its shape (29, 1000000000) claims 2.32e+11 bytes, "
                "more than its 16936 bytes in the file can hold (damaged file?)");
}

// A fixed-length string attribute larger than any seil writes: a damaged type, refused before
// its size is allocated. (HDF5 stores one this large only in dense attribute storage.)
TEST(DemoFileBadInput, AFixedLengthStringOfMegabytesIsRefused) {
  const std::string path = tmp_path("long_fixed_string.h5");
  {
    data::h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
    data::h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    data::h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()));
    data::h5::Handle ocpl(H5Pcreate(H5P_GROUP_CREATE));
    H5Pset_attr_phase_change(ocpl.get(), 0, 0);
    data::h5::Handle group(H5Gcreate2(file.get(), "g", H5P_DEFAULT, ocpl.get(), H5P_DEFAULT));
    data::h5::Handle type(H5Tcopy(H5T_C_S1));
    const std::string text((std::size_t{2} << 20), 'x');
    H5Tset_size(type.get(), text.size());
    data::h5::Handle space(H5Screate(H5S_SCALAR));
    data::h5::Handle attr(H5Acreate2(group.get(), "long", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_GE(H5Awrite(attr.get(), type.get(), text.data()), 0);
  }
  data::h5::Node file = data::h5::open_file(path);
  data::h5::Node group = data::h5::open_group(file, "g");
  std::string message;
  try {
    data::h5::read_attr_string(group, "long");
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_EQ(message, path + ": field 'g/@long': a fixed-length string of 2097152 bytes (damaged file?)");
}

// ---- the whole-file checksum ----

// The depth images, poses and MJCF strings have no HDF5 checksum of their own: one flipped
// byte in them used to read back as a different demonstration.
TEST(DemoFile, ReadersRefuseAFileWhoseBytesNoLongerMatchItsChecksum) {
  const std::string path = tmp_path("checksummed.h5");
  write_file(path, {make_episode(31, 3, true)}, "<mujoco/>");
  EXPECT_TRUE(data::read_demo_header(path).checksum_verified);
  std::string bytes = file_bytes(path);
  ASSERT_EQ(bytes.rfind("seil demonstration file checksum 1\n", 0), 0u);
  bytes[bytes.size() * 2 / 3] = static_cast<char>(bytes[bytes.size() * 2 / 3] ^ 0x04);
  const std::string damaged = tmp_path("checksummed_flipped.h5");
  std::ofstream(damaged, std::ios::binary) << bytes;
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { data::read_demo_header(damaged); }, [&] { data::read_demo(damaged, 0); },
           [&] { data::read_demos(damaged); }, [&] { data::read_demo_model_file(damaged, 0); }}) {
    expect_bad(read, damaged, "damaged: the CRC-32 of its bytes is");
  }
}

// HDF5 1.10.8 can crash decoding a damaged file that has no checksum, so the readers leave
// such files to `seil upgrade` (data/demo_upgrade.h) and name it.
TEST(DemoFile, ReadersRefuseAFileWithoutAChecksumNamingUpgrade) {
  const std::string old_file = SEIL_FUZZ_CORPUS "/demo_file/block_in_bowl_32px.h5";
  ASSERT_EQ(file_bytes(old_file).substr(0, 4), "\x89HDF");
  const std::string refusal =
      old_file +
      ": has no checksum (written by seil before it checksummed whole files, or by another program), and HDF5 "
      "may crash on such a file if it is damaged; `seil upgrade " +
      old_file + " NEW.h5` writes a checksummed copy";
  EXPECT_EQ(testing::error_of([&] { data::read_demo_header(old_file); }), refusal);
  EXPECT_EQ(testing::error_of([&] { data::read_demo(old_file, 0); }), refusal);
  EXPECT_EQ(testing::error_of([&] { data::read_demos(old_file); }), refusal);
  EXPECT_EQ(testing::error_of([&] { data::read_demo_model_file(old_file, 0); }), refusal);

  const data::DemoFileContents contents = data::read_demo_file_unchecked(old_file);
  EXPECT_FALSE(contents.header.checksum_verified);
  EXPECT_EQ(contents.header.num_demos, 1);
  ASSERT_EQ(contents.episodes.size(), 1u);
  EXPECT_EQ(contents.episodes[0].num_steps(), 29u);
  EXPECT_NE(contents.model_xml.find("<mujoco"), std::string::npos);
}

TEST(DemoFile, TheUncheckedReaderReadsCheckedFilesAndComparesModelStrings) {
  const std::string path = tmp_path("checked_unchecked.h5");
  const std::vector<Episode> episodes = {make_episode(41, 2, true), make_episode(42, 3, false)};
  write_file(path, episodes, "<mujoco model='m'/>");
  const data::DemoFileContents contents = data::read_demo_file_unchecked(path);
  EXPECT_TRUE(contents.header.checksum_verified);
  EXPECT_EQ(contents.model_xml, "<mujoco model='m'/>");
  ASSERT_EQ(contents.episodes.size(), 2u);
  expect_same_episode(episodes[1], contents.episodes[1]);

  const std::string mixed = edited_file("mixed_models.h5", [](const data::h5::Node& f) {
    data::h5::write_attr_string(data::h5::open_group(f, "data/demo_1"), "model_file", "<mujoco model='other'/>",
                                data::h5::StringKind::kVariable);
  });
  EXPECT_EQ(unchecked_read_error(mixed),
            mixed +
                ": field 'data/demo_1/@model_file': differs from demo_0's (seil's files hold one model for every "
                "demonstration)");
}

TEST(DemoFileBadInput, MissingFile) { expect_unreadable(tmp_path("does_not_exist.h5"), "", "no such file"); }

TEST(DemoFileBadInput, NotHdf5) {
  const std::string path = tmp_path("not_hdf5.h5");
  std::ofstream(path) << "just some text, not an HDF5 file\n";
  expect_unreadable(path, "", "not an HDF5 file");
}

TEST(DemoFileBadInput, Truncated) {
  const std::string good = tmp_path("before_truncation.h5");
  write_file(good, {make_episode(1, 3, true)});
  const std::string path = tmp_path("truncated.h5");
  std::ofstream(path, std::ios::binary) << file_bytes(good).substr(0, 1000);
  expect_unreadable(path, "", "truncated");
}

// A checksummed HDF5 file holding one group, `group`.
std::string sealed_file_with_group(const std::string& name, const std::string& group) {
  const std::string path = tmp_path(name);
  data::h5::create_group(data::h5::create_file(path, data::kChecksumBlockBytes), group);
  data::write_file_checksum(path);
  return path;
}

TEST(DemoFileBadInput, MissingDataGroup) {
  expect_unreadable(sealed_file_with_group("no_data.h5", "other"), "field 'data'", "missing group");
}

TEST(DemoFileBadInput, MissingEnvArgs) {
  expect_unreadable(sealed_file_with_group("no_env_args.h5", "data"), "data/@env_args", "missing attribute");
}

TEST(DemoFileBadInput, EnvArgsNotJson) {
  const std::string path =
      edited_file("env_args_not_json.h5", [](const data::h5::Node& f) { set_env_args(f, "{nope"); });
  expect_unreadable(path, "data/@env_args", "not valid JSON");
}

TEST(DemoFileBadInput, EnvArgsWithoutFormatVersion) {
  const std::string path = edited_file("no_version.h5", [](const data::h5::Node& f) {
    set_env_args(f, R"({"env_name": "block_stacking", "type": 1, "env_kwargs": {}})");
  });
  expect_unreadable(path, "data/@env_args", "format_version");
}

TEST(DemoFileBadInput, EnvArgsWithoutEnvName) {
  const std::string path = edited_file("no_env_name.h5", [](const data::h5::Node& f) {
    set_env_args(f, R"({"format_version": 1, "type": 1, "env_kwargs": {}})");
  });
  expect_unreadable(path, "data/@env_args", "env_name");
}

TEST(DemoFileBadInput, WrongFormatVersion) {
  const std::string path = edited_file("version_3.h5", [](const data::h5::Node& f) {
    set_env_args(f, R"({"format_version": 3, "env_name": "block_stacking", "type": 1, "env_kwargs": {}})");
  });
  expect_unreadable(path, "data/@env_args", "format_version 3 is not supported (this build reads versions 1 and 2)");
}

// ---- fused clouds (format version 2) ----

// An episode as `seil import` makes it: no camera frames, a fused cloud per observation.
Episode cloud_episode(int steps) {
  Episode e = make_episode(3, steps, true, 0);
  for (std::size_t t = 0; t < e.observations.size(); ++t) {
    Observation& obs = e.observations[t];
    obs.frames.clear();
    for (int i = 0; i < 5 + static_cast<int>(t); ++i) {
      obs.cloud.push_back(Eigen::Vector3f(0.3f + 0.01f * i, -0.1f + 0.002f * t, 0.001f * i * i), kSegmentUnlabelled);
    }
  }
  return e;
}

TEST(DemoFileClouds, RoundTripExactlyAndMarkTheFileVersion2) {
  const std::string path = tmp_path("clouds.h5");
  const Episode want = cloud_episode(3);
  write_file(path, {want});
  EXPECT_EQ(data::read_demo_header(path).env_args["format_version"], data::kDemoFormatVersionClouds);
  const Episode got = data::read_demo(path, 0);
  ASSERT_EQ(got.observations.size(), want.observations.size());
  for (std::size_t t = 0; t < want.observations.size(); ++t) {
    EXPECT_TRUE(got.observations[t].frames.empty());
    EXPECT_EQ(got.observations[t].cloud.p_W, want.observations[t].cloud.p_W) << "observation " << t;
    EXPECT_EQ(got.observations[t].cloud.segments, want.observations[t].cloud.segments);
    EXPECT_EQ(got.observations[t].robot.pose.x, want.observations[t].robot.pose.x);
  }
  // The training path takes the stored cloud as the state, not a fusion of (absent) frames.
  EXPECT_EQ(state_cloud(got.observations[2], FusionOptions{}).p_W, want.observations[2].cloud.p_W);
}

TEST(DemoFileClouds, FilesOfFramesStayVersion1) {
  const std::string path = tmp_path("frames_version.h5");
  write_file(path, {make_episode(1, 2, true)});
  EXPECT_EQ(data::read_demo_header(path).env_args["format_version"], data::kDemoFormatVersion);
  EXPECT_TRUE(data::read_demo(path, 0).observations[0].cloud.empty());
}

TEST(DemoFileClouds, RefusesEpisodesWithCloudsOnlySometimes) {
  Episode e = cloud_episode(2);
  e.observations[1].cloud = PointCloud{};
  data::DemoWriter writer(tmp_path("some_clouds.h5"), env_args(), kLimits);
  expect_bad([&] { writer.add(e); }, tmp_path("some_clouds.h5"), "data/demo_0/obs/cloud_points",
             "observation 1: no fused cloud, observation 0 has one");
  e = cloud_episode(2);
  e.observations[2].cloud.p_W[1].y() = std::nanf("");
  expect_bad([&] { writer.add(e); }, tmp_path("some_clouds.h5"), "data/demo_0/obs/cloud_points",
             "observation 2: a point is not finite");
}

TEST(DemoFileBadInput, CloudSizesDisagreeWithPoints) {
  const std::string path = tmp_path("cloud_sizes.h5");
  write_file(path, {cloud_episode(2)});
  {
    const data::h5::Node file = data::h5::open_file(path, /*writable=*/true);
    const data::h5::Node obs =
        data::h5::open_group(data::h5::open_group(data::h5::open_group(file, "data"), "demo_0"), "obs");
    H5Ldelete(obs.id(), "cloud_sizes", H5P_DEFAULT);
    data::h5::write_dataset(obs, "cloud_sizes", {2}, std::vector<std::int64_t>{5, 7});
  }
  data::write_file_checksum(path);
  expect_bad([&] { data::read_demo(path, 0); }, path, "data/demo_0/obs/cloud_sizes",
             "the sizes sum to 12 points, but cloud_points holds 11");
}

TEST(DemoFileBadInput, IndexOutOfRange) {
  const std::string path = edited_file("range.h5", [](const data::h5::Node&) {});
  expect_bad([&] { data::read_demo(path, 2); }, path, "data/demo_2", "out of range");
  expect_bad([&] { data::read_demo(path, -1); }, path, "data/demo_-1", "out of range");
}

TEST(DemoFileBadInput, MissingDataset) {
  const std::string path =
      edited_file("no_pose.h5", [](const data::h5::Node& f) { remove_link(f, "data/demo_0/obs/robot_pose"); });
  expect_bad([&] { data::read_demo(path, 0); }, path, "data/demo_0/obs/robot_pose", "missing dataset");
  EXPECT_NO_THROW(data::read_demo(path, 1));  // the other demo is intact
}

TEST(DemoFileBadInput, WrongActionShape) {
  const std::string path = edited_file("actions_n4.h5", [](const data::h5::Node& f) {
    remove_link(f, "data/demo_0/actions");
    data::h5::write_dataset<float>(data::h5::open_group(f, "data/demo_0"), "actions", {3, 4},
                                   std::vector<float>(12, 0.0f));
  });
  expect_bad([&] { data::read_demo(path, 0); }, path, "data/demo_0/actions", "expected shape (N, 5), got (3, 4)");
}

TEST(DemoFileBadInput, ObservationLengthDiffersFromNumSamples) {
  const std::string path = edited_file("opening_short.h5", [](const data::h5::Node& f) {
    remove_link(f, "data/demo_1/obs/gripper_opening");
    data::h5::write_dataset<double>(data::h5::open_group(f, "data/demo_1/obs"), "gripper_opening", {2}, {1.0, 0.5});
  });
  expect_bad([&] { data::read_demo(path, 1); }, path, "data/demo_1/obs/gripper_opening",
             "expected shape (N,) with N = 3, got (2,)");
}

// A non-finite number in a pose, an opening or an action is refused where it is read, naming
// the dataset, the step and the component.
void replace_with_one_nan(const data::h5::Node& f, const std::string& group, const std::string& name,
                          std::size_t index) {
  const data::h5::Node parent = data::h5::open_group(f, group);
  std::vector<double> values;
  std::vector<hsize_t> shape;
  {
    const data::h5::Dataset ds(parent, name);
    values = ds.read<double>();
    shape = ds.shape();
  }
  remove_link(f, group + "/" + name);
  values.at(index) = std::numeric_limits<double>::quiet_NaN();
  data::h5::write_dataset<double>(parent, name, shape, values);
}

TEST(DemoFileBadInput, NonFiniteNumbersNameTheirStep) {
  const std::string pose = edited_file("nan_pose.h5", [](const data::h5::Node& f) {
    replace_with_one_nan(f, "data/demo_0/obs", "robot_pose", 4 * 2 + 1);
  });
  expect_bad([&] { data::read_demo(pose, 0); }, pose, "data/demo_0/obs/robot_pose", "step 2 component 1 is nan");
  EXPECT_THROW(data::read_demos(pose), Error);
  EXPECT_NO_THROW(data::read_demo(pose, 1));
  const std::string opening = edited_file("nan_opening.h5", [](const data::h5::Node& f) {
    replace_with_one_nan(f, "data/demo_1/final_obs", "gripper_opening", 0);
  });
  expect_bad([&] { data::read_demo(opening, 1); }, opening, "data/demo_1/final_obs/gripper_opening", "step 0 is nan");
  const std::string action = edited_file("nan_action.h5", [](const data::h5::Node& f) {
    replace_with_one_nan(f, "data/demo_0", "actions_metric", 5 * 1 + 4);
  });
  expect_bad([&] { data::read_demo(action, 0); }, action, "data/demo_0/actions_metric", "step 1 component 4 is nan");
}

TEST(DemoFileBadInput, DepthWithoutIntrinsics) {
  const std::string path = edited_file("no_fx.h5", [](const data::h5::Node& f) {
    const data::h5::Dataset depth(data::h5::open_group(f, "data/demo_0/obs"), "side_depth");
    ASSERT_GE(H5Adelete(depth.id(), "fx"), 0);
  });
  expect_bad([&] { data::read_demo(path, 0); }, path, "data/demo_0/obs/side_depth/@fx", "missing attribute");
}

// Replaces attribute `name` of the side camera's depth of demo_0 with `values`.
void replace_depth_attr(const data::h5::Node& f, const char* name, const std::vector<double>& values) {
  const data::h5::Dataset depth(data::h5::open_group(f, "data/demo_0/obs"), "side_depth");
  ASSERT_GE(H5Adelete(depth.id(), name), 0);
  if (values.size() == 1) {
    data::h5::write_attr<double>(depth.id(), f.file(), depth.field(), name, values[0]);
  } else {
    data::h5::write_attr_array<double>(depth.id(), f.file(), depth.field(), name, values);
  }
}

TEST(DemoFileBadInput, CamerasWithImpossibleIntrinsicsOrPoses) {
  const std::string zero_fx =
      edited_file("zero_fx.h5", [](const data::h5::Node& f) { replace_depth_attr(f, "fx", {0.0}); });
  expect_bad([&] { data::read_demo(zero_fx, 0); }, zero_fx, "data/demo_0/obs/side_depth/@fx",
             "must be a positive finite number, got 0.000000");
  const std::string nan_cy = edited_file("nan_cy.h5", [](const data::h5::Node& f) {
    replace_depth_attr(f, "cy", {std::numeric_limits<double>::quiet_NaN()});
  });
  expect_bad([&] { data::read_demo(nan_cy, 0); }, nan_cy, "data/demo_0/obs/side_depth/@cy", "must be a finite number");
  const std::string scaled = edited_file("scaled_pose.h5", [](const data::h5::Node& f) {
    replace_depth_attr(f, "X_WC", {2, 0, 0, 0.1, 0, 2, 0, 0.2, 0, 0, 2, 0.3, 0, 0, 0, 1});
  });
  expect_bad([&] { data::read_demo(scaled, 0); }, scaled, "data/demo_0/obs/side_depth/@X_WC",
             "not a rigid transform: its rotation part is not orthonormal (R^T R differs from I by 3.000000)");
  const std::string mirrored = edited_file("mirrored_pose.h5", [](const data::h5::Node& f) {
    replace_depth_attr(f, "X_WC", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  });
  expect_bad([&] { data::read_demo(mirrored, 0); }, mirrored, "data/demo_0/obs/side_depth/@X_WC", "a reflection");
}

TEST(DemoFileBadInput, TotalDisagreesWithDemos) {
  const std::string path = edited_file("total.h5", [](const data::h5::Node& f) {
    data::h5::write_attr<std::int64_t>(data::h5::open_group(f, "data"), "total", 5);
  });
  expect_unreadable(path, "data/@total", "5");
}

}  // namespace
}  // namespace seil
