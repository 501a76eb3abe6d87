#pragma once
// Demonstration files: episodes in robomimic's HDF5 layout (docs/datasets.md is the full
// description, written for h5py users).
//
//   data                      @total (int64), @env_args (JSON string)
//   data/demo_K               @num_samples N, @seed, @success, [@model_file]
//     actions (N,5) f32 normalised   actions_metric (N,5) f64   rewards (N,)   dones (N,)
//     states (N,D)   obs/...  (observations 0..N-1)   final_obs/... (observation N)
//     obs/cloud_points (M,3) f32, obs/cloud_sizes (N,) i64   version 2: fused clouds, world frame
//
// Depth is stored as uint16 in units of 1e-4 m, so it reads back within 5e-5 m. Every
// failure (bad input, I/O) throws seil::Error: "FILE: field 'HDF5/PATH': what was found".
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/core/error.h"  // every failure is a seil::Error

namespace seil::data {

// Version 1: each step holds its camera frames. Version 2 adds, per step, a fused cloud
// (obs/cloud_points, obs/cloud_sizes: what `seil import` writes from real cameras). A writer
// marks its file version 2 only if it holds clouds, so files of camera frames stay readable by
// builds that know only version 1; this build reads both.
inline constexpr int kDemoFormatVersion = 1;
inline constexpr int kDemoFormatVersionClouds = 2;
inline constexpr double kDepthScaleM = 1e-4;  // metres per stored depth unit

// What data/@env_args holds, the counts, each demo's seed and the action limits.
struct DemoFileHeader {
  // {"env_name": task, "type": 1, "env_kwargs": {..., "action_limits": {"dpos_m", "drot_rad"}},
  //  "format_version": 1, "seil": {...}}
  nlohmann::json env_args;
  int num_demos = 0;
  long total_samples = 0;            // sum of num_samples (number of actions) over demos
  std::vector<std::uint64_t> seeds;  // every demo's @seed, in demo order
  ActionLimits limits;               // those the normalised actions were made with
  // The file carries seil's whole-file checksum (data/file_checksum.h) and its bytes match it:
  // true for every file the readers accept; false only from read_demo_file_unchecked.
  bool checksum_verified = false;
};

// Writes a demonstration file atomically: everything goes to PATH + ".partial", finish()
// checksums it, flushes it to the disk and renames it to PATH. If the writer is destroyed without finish() (exception,
// interrupt), the .partial file is removed and PATH is untouched.
//
// env_args must be a JSON object with "env_name" (string) and "env_kwargs" (object); the
// writer sets "format_version" and env_kwargs["action_limits"], and "type": 1 if absent.
// model_xml, when non-empty, is stored as every demo's @model_file (robomimic's key).
class DemoWriter {
 public:
  DemoWriter(const std::string& path, nlohmann::json env_args, ActionLimits limits, std::string model_xml = "");
  ~DemoWriter();
  DemoWriter(DemoWriter&&) noexcept;
  DemoWriter& operator=(DemoWriter&&) noexcept;
  DemoWriter(const DemoWriter&) = delete;
  DemoWriter& operator=(const DemoWriter&) = delete;

  // Becomes data/demo_K, K = 0, 1, ... in call order. The episode must have
  // observations.size() == actions.size() + 1, the same cameras (name, size, intrinsics,
  // X_WC) in every observation, and sim_state of one length; a fused cloud (finite points) in
  // every observation or in none. Throws seil::Error otherwise, before writing anything.
  void add(const Episode& episode);
  // Writes data/@total, closes the file and renames it to PATH.
  void finish();

  int num_demos() const;
  long total_samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Every reader first checks the file's checksum (a damaged file is an error before HDF5 reads
// it), then its format version. An HDF5 file without a checksum (written by seil before it
// checksummed whole files, or by another program) is refused, naming `seil upgrade`: HDF5
// 1.10.8 can crash decoding such a file when it is damaged (docs/reliability.md).
// The header: attributes only (cheap: no images).
DemoFileHeader read_demo_header(const std::string& path);
// One whole episode, depth back in metres. limits_out receives the action limits stored in
// env_args (those the normalised actions were made with).
Episode read_demo(const std::string& path, int index, ActionLimits* limits_out = nullptr);
// Every episode, in demo order.
std::vector<Episode> read_demos(const std::string& path);
// The demo's @model_file MJCF string ("" when it has none).
std::string read_demo_model_file(const std::string& path, int index);

// A whole file as the readers see it, for rewriting it (data/demo_upgrade.h).
struct DemoFileContents {
  DemoFileHeader header;
  std::vector<Episode> episodes;
  std::string model_xml;  // every demo's @model_file ("" when they have none)
};
// Reads PATH whether or not it carries a checksum, checking everything else as the readers do.
// HDF5 may crash on a damaged file without one, so only a process whose crash is contained calls
// this: upgrade_demo_file's child process, and the fuzz target.
DemoFileContents read_demo_file_unchecked(const std::string& path);

}  // namespace seil::data
