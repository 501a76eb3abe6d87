#include "seil/jobs/import.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/imageio/depth_png.h"
#include "seil/sensors/recording.h"
#include "seil/sensors/sensor_fusion.h"

namespace seil::jobs {
namespace {

// Observation t's depth images, one per camera, each checked against its calibration.
std::vector<DepthImage> read_step_images(const std::string& episode_dir, std::size_t t,
                                         const sensors::CameraSet& cameras, const std::string& cameras_file) {
  std::vector<DepthImage> images;
  for (const sensors::CameraCalibration& camera : cameras.cameras) {
    const std::string path = sensors::depth_png_path(episode_dir, camera.name, t);
    if (!std::filesystem::exists(path)) {
      throw Error(path + ": missing: step " + std::to_string(t) + " has no depth image from camera " + camera.name);
    }
    DepthImage image = imageio::read_depth_png(path);
    if (image.width != camera.width || image.height != camera.height) {
      throw Error(path + ": step " + std::to_string(t) + ": a " + std::to_string(image.width) + "x" +
                  std::to_string(image.height) + " image, but " + cameras_file + " gives camera " + camera.name + " " +
                  std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    images.push_back(std::move(image));
  }
  return images;
}

}  // namespace

ImportSummary run_import(const ImportOptions& options) {
  Stopwatch clock;
  // Every input is read and checked before the output folder is touched.
  const sensors::CameraSet cameras = sensors::read_cameras_file(options.cameras);
  const sensors::WorkspaceCalibration workspace = sensors::read_workspace_file(options.workspace);
  const sensors::RecordingInfo info = sensors::read_recording_info(options.recording);
  const std::vector<std::string> episode_dirs = sensors::recording_episodes(options.recording);
  const sensors::SensorFusion fusion(cameras, workspace);
  const OutDirLock lock = lock_out_dir(options.out, "seil import");

  const nlohmann::json config = {{"command", "import"},
                                 {"recording", options.recording},
                                 {"cameras", options.cameras},
                                 {"workspace", options.workspace},
                                 {"out", options.out},
                                 {"camera_set", cameras},
                                 {"workspace_settings", workspace}};
  // No "simulation" key: training then evaluates in seil's default scene of the task.
  const nlohmann::json env_kwargs = {{"task", info.task},
                                     {"source", "recording"},
                                     {"recording", options.recording},
                                     {"cameras", cameras},
                                     {"workspace", workspace}};
  const std::string path = options.out + "/demos.h5";
  data::DemoWriter writer(path, {{"env_name", info.task}, {"env_kwargs", env_kwargs}}, ActionLimits{});

  ImportSummary summary;
  summary.task = info.task;
  long observations = 0;
  double points = 0.0, fusion_ms = 0.0;
  for (std::size_t e = 0; e < episode_dirs.size(); ++e) {
    throw_if_interrupted();
    const std::string& dir = episode_dirs[e];
    const sensors::RecordedEpisode recorded = sensors::read_recorded_episode(dir);
    ++summary.recorded;
    if (!recorded.success) {
      ++summary.failures;
      spdlog::info("import: {} failed; not kept", dir);
      continue;
    }
    Episode episode;
    episode.seed = e;  // the episode's place in the recording: a real scene has no seed
    episode.success = true;
    episode.actions = recorded.actions;
    for (std::size_t t = 0; t < recorded.states_B.size(); ++t) {
      Observation obs;
      obs.robot = fusion.to_world(recorded.states_B[t]);
      const auto start = std::chrono::steady_clock::now();
      const std::vector<DepthImage> images = read_step_images(dir, t, cameras, options.cameras);
      obs.cloud = fusion.fuse(images, obs.robot);
      fusion_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (obs.cloud.empty()) throw Error(dir + ": step " + std::to_string(t) + ": the fused cloud is empty");
      points += static_cast<double>(obs.cloud.size());
      ++observations;
      episode.observations.push_back(std::move(obs));
    }
    writer.add(episode);
    ++summary.episodes;
    summary.steps += static_cast<long>(episode.num_steps());
    spdlog::info("import: {} ({} steps) fused and kept; {:.1f} s", dir, episode.num_steps(), clock.seconds());
  }
  throw_if_interrupted();
  if (summary.episodes == 0) {
    throw Error(options.recording + ": none of its " + std::to_string(summary.recorded) +
                " episodes succeeded; no demos.h5 written");
  }
  writer.finish();
  data::write_json(options.out + "/config.json", config);
  summary.points_per_cloud = points / static_cast<double>(observations);
  summary.fusion_ms_per_step = fusion_ms / static_cast<double>(observations);
  summary.seconds = clock.seconds();
  summary.file = path;
  summary.file_bytes = static_cast<std::uint64_t>(std::filesystem::file_size(path));
  data::write_json(options.out + "/summary.json", summary);
  spdlog::info("import {}: {} demonstrations ({} recorded, {} steps, {:.0f} points per cloud) in {:.1f} s -> {}",
               info.task, summary.episodes, summary.recorded, summary.steps, summary.points_per_cloud, summary.seconds,
               path);
  return summary;
}

}  // namespace seil::jobs
