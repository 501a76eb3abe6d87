#include "seil/data/demo_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "seil/core/error.h"
#include "seil/data/file_checksum.h"
#include "seil/data/h5_handles.h"
#include "seil/data/json_file.h"

namespace seil::data {
namespace {

using h5::Dataset;
using h5::Dim;
using h5::Node;

constexpr double kDepthUnitsPerM = 10000.0;  // 1 / kDepthScaleM, exact in binary
constexpr hsize_t kActionSize = 5;
constexpr hsize_t kPoseSize = 4;
// Measured on 256x256 depth: level 9 is 15 % smaller on noise-free depth (no smaller on
// noisy depth) but takes three times as long as level 4.
constexpr int kDeflateLevel = 4;

std::string demo_name(long index) { return "demo_" + std::to_string(index); }

// ---- depth encoding ----

// Round to the nearest 1e-4 m. No return (0, negative, NaN) stays 0, and depth beyond the
// range of uint16 (6.5535 m) is stored as no return: a far-away point is not a point a
// table-top policy can use, and clamping would invent a surface at 6.5 m.
std::uint16_t encode_depth(float depth_m) {
  if (!(depth_m > 0.0f)) return 0;
  const double units = std::round(static_cast<double>(depth_m) * kDepthUnitsPerM);
  return units > 65535.0 ? 0 : static_cast<std::uint16_t>(units);
}

// ---- writing ----

// The per-camera facts the format stores once (attributes), taken from observation 0.
struct CameraLayout {
  std::string name;
  CameraIntrinsics K;
  Eigen::Matrix4d X_WC;
};

bool same_intrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

bool valid_dataset_stem(const std::string& name) {
  return !name.empty() && name != "." && name.find('/') == std::string::npos;
}

// Checks everything add() relies on before the first byte is written, so a rejected
// episode leaves the file as it was.
std::vector<CameraLayout> check_episode(const std::string& path, const std::string& demo, const Episode& episode) {
  auto fail = [&](const std::string& field, const std::string& message) {
    return file_error(path, field.empty() ? demo : demo + "/" + field, message);
  };
  if (episode.observations.size() != episode.actions.size() + 1) {
    throw fail("", "an episode of " + std::to_string(episode.actions.size()) + " actions needs " +
                       std::to_string(episode.actions.size() + 1) + " observations, got " +
                       std::to_string(episode.observations.size()));
  }
  const Observation& first = episode.observations.front();
  std::vector<CameraLayout> cameras;
  for (const CameraFrame& f : first.frames) {
    if (!valid_dataset_stem(f.name)) throw fail("obs", "camera name '" + f.name + "' cannot name a dataset");
    for (const CameraLayout& c : cameras) {
      if (c.name == f.name) throw fail("obs", "camera name '" + f.name + "' appears twice");
    }
    if (f.K.width <= 0 || f.K.height <= 0) {
      throw fail("obs/" + f.name + "_depth",
                 "image size " + std::to_string(f.K.width) + "x" + std::to_string(f.K.height) + " is empty");
    }
    cameras.push_back(CameraLayout{f.name, f.K, f.X_WC.matrix()});
  }
  for (std::size_t t = 0; t < episode.observations.size(); ++t) {
    const Observation& obs = episode.observations[t];
    const std::string step = "observation " + std::to_string(t) + ": ";
    if (obs.cloud.empty() != first.cloud.empty()) {
      throw fail("obs/cloud_points", step + (obs.cloud.empty() ? "no fused cloud, observation 0 has one"
                                                               : "a fused cloud, observation 0 has none"));
    }
    if (obs.cloud.segments.size() != obs.cloud.p_W.size()) {
      throw fail("obs/cloud_points", step + "the cloud's labels do not match its points");
    }
    for (const Eigen::Vector3f& p : obs.cloud.p_W) {
      if (!p.allFinite()) throw fail("obs/cloud_points", step + "a point is not finite");
    }
    if (obs.sim_state.size() != first.sim_state.size()) {
      throw fail("states", step + "sim_state has " + std::to_string(obs.sim_state.size()) +
                               " values, observation 0 has " + std::to_string(first.sim_state.size()));
    }
    if (obs.frames.size() != cameras.size()) {
      throw fail("obs", step + std::to_string(obs.frames.size()) + " camera frames, observation 0 has " +
                            std::to_string(cameras.size()));
    }
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      const CameraFrame& f = obs.frames[c];
      const CameraLayout& layout = cameras[c];
      const std::string field = "obs/" + layout.name + "_depth";
      if (f.name != layout.name) throw fail("obs", step + "camera " + std::to_string(c) + " is '" + f.name + "'");
      // One set of intrinsics and extrinsics per camera dataset: a moving camera would
      // need per-step extrinsics, which format version 1 does not have.
      if (!same_intrinsics(f.K, layout.K)) throw fail(field, step + "intrinsics differ from observation 0");
      if (f.X_WC.matrix() != layout.X_WC) throw fail(field, step + "X_WC differs from observation 0");
      const std::size_t pixels = static_cast<std::size_t>(f.K.width) * f.K.height;
      if (f.depth_m.size() != pixels || f.segments.size() != pixels) {
        throw fail(field, step + "expected " + std::to_string(pixels) + " pixels, got " +
                              std::to_string(f.depth_m.size()) + " depths and " + std::to_string(f.segments.size()) +
                              " segments");
      }
    }
  }
  return cameras;
}

h5::DatasetOptions image_options(const CameraIntrinsics& K) {
  h5::DatasetOptions options;
  // One step per chunk: a training loader reads steps, not pixel columns across steps.
  options.chunk_dims = {1, static_cast<hsize_t>(K.height), static_cast<hsize_t>(K.width)};
  options.deflate_level = kDeflateLevel;
  options.shuffle = true;  // groups the high and low bytes of uint16 depth, which deflate likes
  return options;
}

void write_camera_attrs(const Node& obs, const std::string& dataset, const CameraLayout& camera) {
  Dataset ds(obs, dataset);
  const std::string& file = obs.file();
  const std::string& field = ds.field();
  h5::write_attr<double>(ds.id(), file, field, "depth_scale_m", kDepthScaleM);
  h5::write_attr<std::int64_t>(ds.id(), file, field, "width", camera.K.width);
  h5::write_attr<std::int64_t>(ds.id(), file, field, "height", camera.K.height);
  h5::write_attr<double>(ds.id(), file, field, "fx", camera.K.fx);
  h5::write_attr<double>(ds.id(), file, field, "fy", camera.K.fy);
  h5::write_attr<double>(ds.id(), file, field, "cx", camera.K.cx);
  h5::write_attr<double>(ds.id(), file, field, "cy", camera.K.cy);
  std::vector<double> X_WC(16);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) X_WC[4 * r + c] = camera.X_WC(r, c);  // row-major, as numpy reads it
  }
  h5::write_attr_array<double>(ds.id(), file, field, "X_WC", X_WC);
}

h5::DatasetOptions cloud_options(std::size_t points) {
  h5::DatasetOptions options;
  options.chunk_dims = {std::min<hsize_t>(points, 65536), 3};
  options.deflate_level = kDeflateLevel;
  options.shuffle = true;
  return options;
}

// The fused clouds of observations [first, first + count): their points one after another, and
// how many each has. Labels are not stored: a fused real cloud has none (kSegmentUnlabelled).
void write_clouds(const Node& obs, const Episode& episode, std::size_t first, std::size_t count) {
  std::vector<float> points;
  std::vector<std::int64_t> sizes;
  for (std::size_t t = first; t < first + count; ++t) {
    const PointCloud& cloud = episode.observations[t].cloud;
    sizes.push_back(static_cast<std::int64_t>(cloud.size()));
    for (const Eigen::Vector3f& p : cloud.p_W) points.insert(points.end(), {p.x(), p.y(), p.z()});
  }
  const hsize_t m = points.size() / 3;
  h5::write_dataset(obs, "cloud_points", {m, 3}, points, cloud_options(m));
  h5::write_dataset(obs, "cloud_sizes", {static_cast<hsize_t>(count)}, sizes);
}

// Writes observations [first, first + count) as group `name` of the demo.
void write_observations(const Node& demo, const std::string& name, const Episode& episode, std::size_t first,
                        std::size_t count, const std::vector<CameraLayout>& cameras) {
  Node obs = h5::create_group(demo, name);
  const hsize_t n = count;
  std::vector<double> pose, opening;
  std::vector<std::uint8_t> holding;
  for (std::size_t t = first; t < first + count; ++t) {
    const RobotState& robot = episode.observations[t].robot;
    pose.insert(pose.end(), {robot.pose.x, robot.pose.y, robot.pose.z, robot.pose.yaw});
    opening.push_back(robot.opening);
    holding.push_back(robot.holding ? 1 : 0);
  }
  h5::write_dataset(obs, "robot_pose", {n, kPoseSize}, pose);
  h5::write_dataset(obs, "gripper_opening", {n}, opening);
  h5::write_dataset(obs, "holding", {n}, holding);

  nlohmann::json names = nlohmann::json::array();
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const CameraLayout& camera = cameras[c];
    names.push_back(camera.name);
    const std::size_t pixels = static_cast<std::size_t>(camera.K.width) * camera.K.height;
    std::vector<std::uint16_t> depth;
    std::vector<std::uint8_t> segments;
    depth.reserve(count * pixels);
    segments.reserve(count * pixels);
    for (std::size_t t = first; t < first + count; ++t) {
      const CameraFrame& f = episode.observations[t].frames[c];
      for (float d : f.depth_m) depth.push_back(encode_depth(d));
      segments.insert(segments.end(), f.segments.begin(), f.segments.end());
    }
    const std::vector<hsize_t> dims = {n, static_cast<hsize_t>(camera.K.height), static_cast<hsize_t>(camera.K.width)};
    h5::write_dataset(obs, camera.name + "_depth", dims, depth, image_options(camera.K));
    write_camera_attrs(obs, camera.name + "_depth", camera);
    h5::write_dataset(obs, camera.name + "_segmentation", dims, segments, image_options(camera.K));
  }
  h5::write_attr_string(obs, "cameras", names.dump());
  if (!episode.observations[first].cloud.empty()) write_clouds(obs, episode, first, count);
}

// sim_state of observations [first, first + count) as a (count, D) matrix.
std::vector<double> stack_states(const Episode& episode, std::size_t first, std::size_t count) {
  std::vector<double> states;
  for (std::size_t t = first; t < first + count; ++t) {
    const auto& s = episode.observations[t].sim_state;
    states.insert(states.end(), s.begin(), s.end());
  }
  return states;
}

// Validates the caller's env_args and adds what the format owns.
nlohmann::json complete_env_args(const std::string& path, nlohmann::json env_args, const ActionLimits& limits) {
  const std::string field = "data/@env_args";
  if (!env_args.is_object())
    throw file_error(path, field, "env_args must be a JSON object, got " + json_excerpt(env_args));
  if (!env_args.contains("env_name") || !env_args["env_name"].is_string()) {
    throw file_error(path, field, "env_args needs a string \"env_name\"");
  }
  if (!env_args.contains("env_kwargs")) env_args["env_kwargs"] = nlohmann::json::object();
  if (!env_args["env_kwargs"].is_object()) throw file_error(path, field, "env_args \"env_kwargs\" must be an object");
  if (!(limits.dpos_m > 0.0) || !(limits.drot_rad > 0.0)) {
    throw file_error(path, field,
                     "action limits must be positive, got dpos_m " + std::to_string(limits.dpos_m) + ", drot_rad " +
                         std::to_string(limits.drot_rad));
  }
  env_args["format_version"] = kDemoFormatVersion;
  if (!env_args.contains("type")) env_args["type"] = 1;  // robomimic's EnvType.ROBOSUITE_TYPE slot
  env_args["env_kwargs"]["action_limits"] = {{"dpos_m", limits.dpos_m}, {"drot_rad", limits.drot_rad}};
  return env_args;
}

// ---- reading ----

// Reads the per-step observation datasets of group `name` into observations[0..n).
// NaN or infinity in a pose, an opening or an action would only surface far downstream (an
// empty projection, a NaN loss): refused here, naming the dataset, the step and the component.
void check_finite(const Node& node, const Dataset& ds, const std::vector<double>& values, std::size_t row_size) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) continue;
    throw file_error(node.file(), ds.field(),
                     "step " + std::to_string(i / row_size) +
                         (row_size > 1 ? " component " + std::to_string(i % row_size) : std::string()) + " is " +
                         std::to_string(values[i]) + ": expected a finite number");
  }
}

// A camera's focal length (positive) or principal point (any finite number).
double read_intrinsic(hid_t id, const std::string& file, const std::string& field, const char* name, bool positive) {
  const double v = h5::read_attr<double>(id, file, field, name);
  if (!std::isfinite(v) || (positive && !(v > 0.0))) {
    throw file_error(
        file, field + "/@" + name,
        std::string("must be a ") + (positive ? "positive " : "") + "finite number, got " + std::to_string(v));
  }
  return v;
}

// A 4 x 4 row-major camera pose that must be rigid (core/pose.h).
Eigen::Matrix4d read_rigid_transform(hid_t id, const std::string& file, const std::string& field, const char* name) {
  const auto X = h5::read_attr_array<double>(id, file, field, name, 16);
  const Eigen::Matrix4d T = matrix_of_row_major(X.data());
  const std::string problem = rigid_transform_problem(T);
  if (!problem.empty()) throw file_error(file, field + "/@" + name, problem);
  return T;
}

void read_clouds(const Node& obs, hsize_t n, std::vector<Observation>& observations) {
  Dataset sizes_ds(obs, "cloud_sizes");
  sizes_ds.expect_shape({Dim(n, "N")});
  Dataset points_ds(obs, "cloud_points");
  points_ds.expect_shape({Dim::kAny, 3});
  const auto sizes = sizes_ds.read<std::int64_t>();
  std::int64_t total = 0;
  for (hsize_t t = 0; t < n; ++t) {
    if (sizes[t] <= 0) {
      throw file_error(obs.file(), sizes_ds.field(),
                       "step " + std::to_string(t) + " has " + std::to_string(sizes[t]) + " points: expected some");
    }
    total += sizes[t];
  }
  if (total != static_cast<std::int64_t>(points_ds.shape()[0])) {
    throw file_error(obs.file(), sizes_ds.field(),
                     "the sizes sum to " + std::to_string(total) + " points, but cloud_points holds " +
                         std::to_string(points_ds.shape()[0]));
  }
  const auto points = points_ds.read<float>();
  std::size_t at = 0;
  for (hsize_t t = 0; t < n; ++t) {
    PointCloud& cloud = observations[t].cloud;
    cloud.reserve(static_cast<std::size_t>(sizes[t]));
    for (std::int64_t i = 0; i < sizes[t]; ++i, at += 3) {
      const Eigen::Vector3f p(points[at], points[at + 1], points[at + 2]);
      if (!p.allFinite()) {
        throw file_error(obs.file(), points_ds.field(),
                         "point " + std::to_string(at / 3) + " (step " + std::to_string(t) + ") is not finite");
      }
      cloud.push_back(p, kSegmentUnlabelled);
    }
  }
}

void read_observations(const Node& demo, const std::string& name, hsize_t n, std::vector<Observation>& observations) {
  Node obs = h5::open_group(demo, name);
  Dataset pose_ds(obs, "robot_pose");
  pose_ds.expect_shape({Dim(n, "N"), kPoseSize});
  Dataset opening_ds(obs, "gripper_opening");
  opening_ds.expect_shape({Dim(n, "N")});
  Dataset holding_ds(obs, "holding");
  holding_ds.expect_shape({Dim(n, "N")});
  const auto pose = pose_ds.read<double>();
  const auto opening = opening_ds.read<double>();
  const auto holding = holding_ds.read<std::uint8_t>();
  check_finite(obs, pose_ds, pose, kPoseSize);
  check_finite(obs, opening_ds, opening, 1);
  for (hsize_t t = 0; t < n; ++t) {
    RobotState& robot = observations[t].robot;
    robot.pose = Pose{pose[4 * t], pose[4 * t + 1], pose[4 * t + 2], pose[4 * t + 3]};
    robot.opening = opening[t];
    robot.holding = holding[t] != 0;
  }

  if (h5::has_link(obs, "cloud_points")) read_clouds(obs, n, observations);

  nlohmann::json names;
  const std::string names_text = h5::read_attr_string(obs, "cameras");
  try {
    names = nlohmann::json::parse(names_text);
  } catch (const nlohmann::json::exception&) {
    names = nullptr;
  }
  const bool names_ok =
      names.is_array() && std::all_of(names.begin(), names.end(), [](const auto& v) { return v.is_string(); });
  if (!names_ok) throw obs.error(obs.attr_field("cameras"), "expected a JSON array of names, got " + names_text);

  for (const auto& camera_name : names) {
    const std::string camera = camera_name.get<std::string>();
    Dataset depth_ds(obs, camera + "_depth");
    depth_ds.expect_shape({Dim(n, "N"), Dim::kAny, Dim::kAny});
    depth_ds.expect_integer(2, false);
    const hsize_t height = depth_ds.shape()[1], width = depth_ds.shape()[2];
    const hid_t id = depth_ds.id();
    const std::string& file = obs.file();
    const std::string& field = depth_ds.field();

    CameraFrame frame;
    frame.name = camera;
    const auto stored_width = h5::read_attr<std::int64_t>(id, file, field, "width");
    const auto stored_height = h5::read_attr<std::int64_t>(id, file, field, "height");
    if (stored_width != static_cast<std::int64_t>(width) || stored_height != static_cast<std::int64_t>(height)) {
      throw file_error(file, field,
                       "@width x @height = " + std::to_string(stored_width) + "x" + std::to_string(stored_height) +
                           " disagrees with the dataset's shape " + h5::shape_string(depth_ds.shape()));
    }
    frame.K.width = static_cast<int>(width);
    frame.K.height = static_cast<int>(height);
    frame.K.fx = read_intrinsic(id, file, field, "fx", /*positive=*/true);
    frame.K.fy = read_intrinsic(id, file, field, "fy", /*positive=*/true);
    frame.K.cx = read_intrinsic(id, file, field, "cx", /*positive=*/false);
    frame.K.cy = read_intrinsic(id, file, field, "cy", /*positive=*/false);
    const Eigen::Matrix4d X_WC = read_rigid_transform(id, file, field, "X_WC");
    frame.X_WC.matrix() = X_WC;
    const double scale = h5::read_attr<double>(id, file, field, "depth_scale_m");
    if (!(scale > 0.0)) {
      throw file_error(file, field + "/@depth_scale_m", "must be positive, got " + std::to_string(scale));
    }

    Dataset segments_ds(obs, camera + "_segmentation");
    segments_ds.expect_shape({Dim(n, "N"), height, width});
    segments_ds.expect_integer(1, false);

    const auto depth = depth_ds.read<std::uint16_t>();
    const auto segments = segments_ds.read<std::uint8_t>();
    const std::size_t pixels = static_cast<std::size_t>(width * height);
    for (hsize_t t = 0; t < n; ++t) {
      CameraFrame& f = observations[t].frames.emplace_back(frame);
      const auto* d = depth.data() + t * pixels;
      f.depth_m.resize(pixels);
      for (std::size_t i = 0; i < pixels; ++i) f.depth_m[i] = static_cast<float>(d[i] * scale);
      f.segments.assign(segments.begin() + t * pixels, segments.begin() + (t + 1) * pixels);
    }
  }
}

// Copies rows of a (rows, D) states dataset into observations[offset + row].sim_state.
void read_states(const Dataset& ds, std::vector<Observation>& observations, std::size_t offset) {
  const auto values = ds.read<double>();
  const std::size_t dim = ds.shape()[1];
  for (std::size_t row = 0; row < ds.shape()[0]; ++row) {
    observations[offset + row].sim_state.assign(values.begin() + row * dim, values.begin() + (row + 1) * dim);
  }
}

enum class Unchecked { kRefused, kRead };

// The file's checksum, checked before HDF5 opens it. An HDF5 file without one is refused
// unless the caller contains HDF5's crashes (read_demo_file_unchecked).
FileChecksum check_before_opening(const std::string& path, Unchecked unchecked) {
  const FileChecksum checksum = verify_file_checksum(path);
  if (checksum == FileChecksum::kAbsent && unchecked == Unchecked::kRefused) {
    h5::silence_errors();
    if (H5Fis_hdf5(path.c_str()) > 0) {  // only looks for the signature: decodes nothing
      throw file_error(path, "",
                       "has no checksum (written by seil before it checksummed whole files, or by another "
                       "program), and HDF5 may crash on such a file if it is damaged; `seil upgrade " +
                           path + " NEW.h5` writes a checksummed copy");
    }
  }
  return checksum;  // a file that is not HDF5 at all is left to open_file to name
}

// An open demonstration file whose header has been checked.
class DemoReader {
 public:
  explicit DemoReader(const std::string& path, Unchecked unchecked = Unchecked::kRefused)
      : checksum_(check_before_opening(path, unchecked)),
        file_(h5::open_file(path)),
        data_(h5::open_group(file_, "data")) {
    header_.checksum_verified = checksum_ == FileChecksum::kVerified;
    header_.env_args = parse_env_args();
    header_.limits = parse_limits();
    count_demos();
  }

  const DemoFileHeader& header() const { return header_; }
  const ActionLimits& limits() const { return header_.limits; }

  Node open_demo(int index) const {
    if (index < 0 || index >= header_.num_demos) {
      throw data_.error(data_.child(demo_name(index)), "demo index " + std::to_string(index) +
                                                           " out of range: the file has " +
                                                           std::to_string(header_.num_demos) + " demos");
    }
    return h5::open_group(data_, demo_name(index));
  }

  std::string model_file(int index) const {
    Node demo = open_demo(index);
    return h5::has_attr(demo.id(), "model_file") ? h5::read_attr_string(demo, "model_file") : std::string();
  }

  Episode read(int index) const {
    Node demo = open_demo(index);
    const hsize_t n = num_samples(demo);
    Episode episode;
    episode.seed = h5::read_attr<std::uint64_t>(demo, "seed");
    episode.success = h5::read_attr<std::int64_t>(demo, "success") != 0;
    episode.actions = read_actions(demo, n);
    Dataset rewards(demo, "rewards");
    rewards.expect_shape({Dim(n, "N")});
    Dataset dones(demo, "dones");
    dones.expect_shape({Dim(n, "N")});

    episode.observations.resize(n + 1);
    Dataset states(demo, "states");
    states.expect_shape({Dim(n, "N"), Dim::kAny});
    read_states(states, episode.observations, 0);
    read_observations(demo, "obs", n, episode.observations);

    std::vector<Observation> final_obs(1);
    read_observations(demo, "final_obs", 1, final_obs);
    Dataset final_states(h5::open_group(demo, "final_obs"), "states");
    final_states.expect_shape({1, Dim(states.shape()[1], "D")});
    read_states(final_states, final_obs, 0);
    episode.observations[n] = std::move(final_obs[0]);
    return episode;
  }

 private:
  nlohmann::json parse_env_args() const {
    const std::string field = data_.attr_field("env_args");
    const std::string text = h5::read_attr_string(data_, "env_args");
    nlohmann::json env_args;
    try {
      env_args = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw data_.error(field, std::string("not valid JSON: ") + e.what());
    }
    if (!env_args.is_object()) throw data_.error(field, "expected a JSON object, got " + json_excerpt(env_args));
    if (!env_args.contains("format_version")) {
      throw data_.error(field, "missing \"format_version\" (not a seil demo file, or one older than version 1)");
    }
    const auto& version = env_args["format_version"];
    if (!version.is_number_integer() ||
        (version.get<long>() != kDemoFormatVersion && version.get<long>() != kDemoFormatVersionClouds)) {
      throw data_.error(
          field, "format_version " + json_excerpt(version) + " is not supported (this build reads versions " +
                     std::to_string(kDemoFormatVersion) + " and " + std::to_string(kDemoFormatVersionClouds) + ")");
    }
    if (!env_args.contains("env_name") || !env_args["env_name"].is_string()) {
      throw data_.error(field, "missing string \"env_name\"");
    }
    if (!env_args.contains("env_kwargs") || !env_args["env_kwargs"].is_object()) {
      throw data_.error(field, "missing object \"env_kwargs\"");
    }
    return env_args;
  }

  ActionLimits parse_limits() const {
    const auto& kwargs = header_.env_args["env_kwargs"];
    const auto limits = kwargs.find("action_limits");
    auto positive = [&](const char* key) {
      return limits != kwargs.end() && limits->is_object() && limits->contains(key) && (*limits)[key].is_number() &&
             (*limits)[key].get<double>() > 0.0;
    };
    if (!positive("dpos_m") || !positive("drot_rad")) {
      throw data_.error(data_.attr_field("env_args"),
                        "env_kwargs.action_limits needs positive dpos_m and drot_rad, got " +
                            (limits == kwargs.end() ? std::string("none") : json_excerpt(*limits)));
    }
    return ActionLimits{(*limits)["dpos_m"].get<double>(), (*limits)["drot_rad"].get<double>()};
  }

  // Counts demo_0 .. demo_{n-1} (robomimic's naming) and checks @total against them.
  void count_demos() {
    std::vector<long> indices;
    for (const std::string& name : h5::child_names(data_)) {
      // Only canonical names count ("demo_07" or a 20-digit index is some other link).
      const bool digits =
          name.size() > 5 && name.size() <= 14 && name.find_first_not_of("0123456789", 5) == std::string::npos;
      if (name.rfind("demo_", 0) != 0 || !digits) continue;
      const long index = std::stol(name.substr(5));
      if (name == demo_name(index)) indices.push_back(index);
    }
    std::sort(indices.begin(), indices.end());
    for (std::size_t i = 0; i < indices.size(); ++i) {
      if (indices[i] != static_cast<long>(i)) {
        throw data_.error(data_.child(demo_name(static_cast<long>(i))),
                          "missing group (demos must be numbered 0.." + std::to_string(indices.size() - 1) + ")");
      }
    }
    header_.num_demos = static_cast<int>(indices.size());
    long sum = 0;
    for (int i = 0; i < header_.num_demos; ++i) {
      const Node demo = h5::open_group(data_, demo_name(i));
      sum += static_cast<long>(num_samples(demo));
      header_.seeds.push_back(h5::read_attr<std::uint64_t>(demo, "seed"));
    }
    header_.total_samples = h5::read_attr<std::int64_t>(data_, "total");
    if (header_.total_samples != sum) {
      throw data_.error(data_.attr_field("total"), std::to_string(header_.total_samples) +
                                                       " disagrees with the demos' num_samples, which sum to " +
                                                       std::to_string(sum));
    }
  }

  static hsize_t num_samples(const Node& demo) {
    const auto n = h5::read_attr<std::int64_t>(demo, "num_samples");
    if (n < 0) throw demo.error(demo.attr_field("num_samples"), "expected a count, got " + std::to_string(n));
    return static_cast<hsize_t>(n);
  }

  std::vector<Action> read_actions(const Node& demo, hsize_t n) const {
    Dataset metric_ds(demo, "actions_metric");
    metric_ds.expect_shape({Dim(n, "N"), kActionSize});
    Dataset normalized_ds(demo, "actions");
    normalized_ds.expect_shape({Dim(n, "N"), kActionSize});
    const auto metric = metric_ds.read<double>();
    const auto normalized = normalized_ds.read<float>();
    check_finite(demo, metric_ds, metric, kActionSize);
    std::vector<Action> actions(n);
    for (hsize_t t = 0; t < n; ++t) {
      const double* a = metric.data() + kActionSize * t;
      actions[t] = Action{a[0], a[1], a[2], a[3], a[4]};
      // The two datasets are one fact twice; a file where they disagree was edited by hand
      // or written with other limits, and training on it would be silently wrong.
      const NormalizedAction expected = normalize(actions[t], header_.limits);
      for (hsize_t k = 0; k < kActionSize; ++k) {
        const float got = normalized[kActionSize * t + k];
        if (!(std::abs(got - expected[k]) <= 1e-5f)) {
          throw file_error(demo.file(), normalized_ds.field(),
                           "step " + std::to_string(t) + " component " + std::to_string(k) + " is " +
                               std::to_string(got) + ", but normalize(actions_metric) with the file's limits gives " +
                               std::to_string(expected[k]));
        }
      }
    }
    return actions;
  }

  FileChecksum checksum_;  // first: nothing reaches HDF5 before the bytes are checked
  Node file_;
  Node data_;
  DemoFileHeader header_;
};

}  // namespace

// ---- DemoWriter ----

struct DemoWriter::Impl {
  std::string path;
  std::string partial;
  nlohmann::json env_args;
  ActionLimits limits;
  std::string model_xml;
  std::optional<Node> file;
  std::optional<Node> data;
  int num_demos = 0;
  long total = 0;
  bool clouds = false;  // some demo holds fused clouds: the file is version 2
  bool finished = false;
  bool broken = false;  // a write failed half-way: the file must not be published

  void close() {
    data.reset();
    file.reset();
  }
};

DemoWriter::DemoWriter(const std::string& path, nlohmann::json env_args, ActionLimits limits, std::string model_xml)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->partial = path + ".partial";
  impl_->env_args = complete_env_args(path, std::move(env_args), limits);
  impl_->limits = limits;
  impl_->model_xml = std::move(model_xml);
  try {
    impl_->file.emplace(h5::create_file(impl_->partial, kChecksumBlockBytes));
    impl_->data.emplace(h5::create_group(*impl_->file, "data"));
  } catch (...) {
    impl_->close();
    std::remove(impl_->partial.c_str());
    throw;
  }
}

DemoWriter::~DemoWriter() {
  if (!impl_ || impl_->finished) return;
  impl_->close();
  std::remove(impl_->partial.c_str());
}

DemoWriter::DemoWriter(DemoWriter&&) noexcept = default;

DemoWriter& DemoWriter::operator=(DemoWriter&& other) noexcept {
  if (this != &other) {
    DemoWriter discarded(std::move(*this));  // an unfinished file being replaced is removed
    impl_ = std::move(other.impl_);
  }
  return *this;
}

int DemoWriter::num_demos() const { return impl_->num_demos; }
long DemoWriter::total_samples() const { return impl_->total; }

void DemoWriter::add(const Episode& episode) {
  Impl& w = *impl_;
  if (w.finished) throw file_error(w.path, "", "add() after finish()");
  if (w.broken) throw file_error(w.partial, "", "an earlier write failed; the file cannot be completed");
  const std::string name = demo_name(w.num_demos);
  const std::vector<CameraLayout> cameras = check_episode(w.path, "data/" + name, episode);
  const std::size_t n = episode.num_steps();
  const hsize_t N = n;
  const hsize_t D = episode.observations.front().sim_state.size();
  try {
    Node demo = h5::create_group(*w.data, name);
    h5::write_attr<std::int64_t>(demo, "num_samples", static_cast<std::int64_t>(n));
    h5::write_attr<std::uint64_t>(demo, "seed", episode.seed);
    h5::write_attr<std::int64_t>(demo, "success", episode.success ? 1 : 0);
    if (!w.model_xml.empty()) h5::write_attr_string(demo, "model_file", w.model_xml, h5::StringKind::kVariable);

    std::vector<float> normalized;
    std::vector<double> metric, rewards(n, 0.0);
    std::vector<std::int64_t> dones(n, 0);
    for (const Action& a : episode.actions) {
      const NormalizedAction u = normalize(a, w.limits);
      normalized.insert(normalized.end(), u.begin(), u.end());
      metric.insert(metric.end(), {a.p_open, a.dx, a.dy, a.dz, a.dyaw});
    }
    if (n > 0) {
      rewards[n - 1] = episode.success ? 1.0 : 0.0;  // robomimic's sparse reward
      dones[n - 1] = 1;
    }
    h5::write_dataset(demo, "actions", {N, kActionSize}, normalized);
    h5::write_dataset(demo, "actions_metric", {N, kActionSize}, metric);
    h5::write_dataset(demo, "rewards", {N}, rewards);
    h5::write_dataset(demo, "dones", {N}, dones);
    h5::write_dataset(demo, "states", {N, D}, stack_states(episode, 0, n));

    write_observations(demo, "obs", episode, 0, n, cameras);
    write_observations(demo, "final_obs", episode, n, 1, cameras);
    Node final_obs = h5::open_group(demo, "final_obs");
    h5::write_dataset(final_obs, "states", {1, D}, stack_states(episode, n, 1));
  } catch (...) {
    w.broken = true;
    throw;
  }
  ++w.num_demos;
  w.total += static_cast<long>(n);
  w.clouds = w.clouds || !episode.observations.front().cloud.empty();
}

void DemoWriter::finish() {
  Impl& w = *impl_;
  if (w.finished) throw file_error(w.path, "", "finish() called twice");
  if (w.broken) throw file_error(w.partial, "", "an earlier write failed; the file cannot be completed");
  // Whatever fails from here on, the destructor removes the .partial and PATH stays as it was.
  w.broken = true;
  h5::write_attr<std::int64_t>(*w.data, "total", w.total);
  // Written last: only now is it known whether the file needs version 2.
  w.env_args["format_version"] = w.clouds ? kDemoFormatVersionClouds : kDemoFormatVersion;
  h5::write_attr_string(*w.data, "env_args", w.env_args.dump(4));
  w.data.reset();
  // Closing flushes; a failure here (disk full) must not publish a damaged file.
  const bool closed = w.file->handle().reset();
  w.file.reset();
  if (!closed) {
    const std::string detail = h5::take_error_detail();
    throw file_error(w.partial, "", "cannot close the file" + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
  }
  write_file_checksum(w.partial);
  if (std::rename(w.partial.c_str(), w.path.c_str()) != 0) {
    throw file_error(w.path, "", "cannot rename " + w.partial + " to it: " + std::strerror(errno));
  }
  w.broken = false;
  w.finished = true;
}

// ---- readers ----

DemoFileHeader read_demo_header(const std::string& path) { return DemoReader(path).header(); }

Episode read_demo(const std::string& path, int index, ActionLimits* limits_out) {
  DemoReader reader(path);
  Episode episode = reader.read(index);
  if (limits_out != nullptr) *limits_out = reader.limits();
  return episode;
}

std::vector<Episode> read_demos(const std::string& path) {
  DemoReader reader(path);
  std::vector<Episode> episodes;
  episodes.reserve(reader.header().num_demos);
  for (int i = 0; i < reader.header().num_demos; ++i) episodes.push_back(reader.read(i));
  return episodes;
}

std::string read_demo_model_file(const std::string& path, int index) {
  DemoReader reader(path);
  return reader.model_file(index);
}

DemoFileContents read_demo_file_unchecked(const std::string& path) {
  DemoReader reader(path, Unchecked::kRead);
  DemoFileContents contents;
  contents.header = reader.header();
  for (int i = 0; i < reader.header().num_demos; ++i) {
    contents.episodes.push_back(reader.read(i));
    std::string model = reader.model_file(i);
    if (i == 0) {
      contents.model_xml = std::move(model);
    } else if (model != contents.model_xml) {
      throw file_error(path, "data/" + demo_name(i) + "/@model_file",
                       "differs from demo_0's (seil's files hold one model for every demonstration)");
    }
  }
  return contents;
}

}  // namespace seil::data
