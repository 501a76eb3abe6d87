#include "seil/jobs/collect.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/sensors/simulated_recording.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/episode_workers.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/viz/episode_video.h"

namespace seil::jobs {
namespace {

nlohmann::json options_json(const CollectOptions& o, const sim::SimulationConfig& sim, int max_attempts) {
  return {{"command", "collect"},
          {"task", o.task},
          {"episodes", o.episodes},
          {"seed", o.seed},
          {"out", o.out},
          {"video", o.video},
          {"camera_resolution", o.camera_resolution},
          {"max_attempts", max_attempts},
          {"workers", o.workers},
          {"record", o.record},
          {"sensor_model", o.sensor_model},
          {"simulation", sim::simulation_config_json(sim)}};
}

}  // namespace

CollectSummary run_collect(const CollectOptions& options) {
  if (options.episodes <= 0) throw Error("--episodes must be positive, got " + std::to_string(options.episodes));
  if (options.workers < 0) {
    throw Error("--workers must be 0 (one per hardware thread) or positive, got " + std::to_string(options.workers));
  }
  if (options.camera_resolution < 16 || options.camera_resolution > 2048) {
    throw Error("--camera-resolution must be in [16, 2048], got " + std::to_string(options.camera_resolution));
  }
  std::unique_ptr<tasks::Task> task = tasks::make_task(options.task);  // validates the name before any output
  const sensors::RecordingRequest record{options.record, options.sensor_model};
  const sensors::SensorModel sensor_model = record.sensor_model();
  const int max_attempts = options.max_attempts > 0
                               ? options.max_attempts
                               : static_cast<int>(std::min<long long>(INT_MAX, 2LL * options.episodes + 10));
  const OutDirLock lock = lock_out_dir(options.out, "seil collect");

  sim::SimulationConfig sim_config;
  sim_config.rig = sim::CameraRigConfig::reference(options.camera_resolution);
  // config.json is written with the file it describes: a failed collection into a folder
  // that holds an earlier one must leave that one's description standing.
  const nlohmann::json config = options_json(options, sim_config, max_attempts);

  tasks::Environment env(std::move(task), sim_config);
  nlohmann::json env_kwargs = {{"task", options.task},
                               {"seed", options.seed},
                               {"max_steps", env.max_steps()},
                               {"simulation", sim::simulation_config_json(sim_config)}};
  const std::string path = options.out + "/demos.h5";
  data::DemoWriter writer(path, {{"env_name", options.task}, {"env_kwargs", env_kwargs}}, sim_config.limits,
                          env.sim().xml());

  const std::unique_ptr<sensors::SimulatedRecording> recording = record.open(options.task, sensor_model);

  std::unique_ptr<viz::EpisodeVideo> video;
  if (options.video) video = std::make_unique<viz::EpisodeVideo>(env.sim(), options.out + "/videos");
  tasks::RolloutOptions rollout_options;
  if (video) rollout_options.on_step = [&video](const sim::Simulation& sim) { video->add_frame(sim); };

  // Attempts run in waves of one per worker and are kept in attempt order, so the file is
  // the same for any number of workers (a wave may run a few episodes that are not needed).
  const int workers = video ? 1 : tasks::worker_count(options.workers, max_attempts);
  const tasks::EnvironmentPool envs(env, workers);
  Stopwatch clock;
  int attempts = 0, successes = 0;
  long stored_steps = 0, all_steps = 0;
  while (successes < options.episodes && attempts < max_attempts) {
    throw_if_interrupted();
    const int wave = std::min(workers, max_attempts - attempts);
    std::vector<Episode> episodes(wave);
    for_each_episode(envs.envs(), wave, [&](tasks::Environment& worker_env, int i) {
      const std::uint64_t episode_seed = derive_seed(options.seed, static_cast<std::uint64_t>(attempts + i));
      episodes[i] = tasks::expert_episode(worker_env, episode_seed, rollout_options);
    });
    for (Episode& episode : episodes) {
      if (successes == options.episodes) break;
      if (video) video->finish_episode(attempts, episode.success);
      ++attempts;
      all_steps += static_cast<long>(episode.num_steps());
      if (episode.success) {
        writer.add(episode);
        if (recording) recording->add(episode);
        ++successes;
        stored_steps += static_cast<long>(episode.num_steps());
      }
      spdlog::info("collect {}: episode {} (seed {}) {} in {} steps; kept {}/{}, {:.1f} s", options.task, attempts,
                   episode.seed, episode.success ? "succeeded" : "FAILED", episode.num_steps(), successes,
                   options.episodes, clock.seconds());
    }
  }
  throw_if_interrupted();
  if (successes < options.episodes) {
    throw Error(
        "collect " + options.task + ": only " + std::to_string(successes) + " of " + std::to_string(options.episodes) +
        " expert episodes succeeded in " + std::to_string(attempts) + " attempts; " +
        (std::filesystem::exists(path) ? path + " (an earlier collection) is left unchanged" : "no demos.h5 written"));
  }
  writer.finish();
  if (recording) recording->finish();
  data::write_json(options.out + "/config.json", config);

  const CollectSummary summary{options.task,
                               successes,
                               attempts,
                               successes,
                               attempts - successes,
                               static_cast<double>(successes) / attempts,
                               static_cast<double>(all_steps) / attempts,
                               static_cast<double>(stored_steps) / successes,
                               clock.seconds(),
                               path,
                               static_cast<std::uint64_t>(std::filesystem::file_size(path))};
  data::write_json(options.out + "/summary.json", summary);
  spdlog::info("collect {}: {} demonstrations ({} attempts) in {:.1f} s -> {}", options.task, successes, attempts,
               clock.seconds(), path);
  return summary;
}

}  // namespace seil::jobs
