#include "seil/jobs/teleop.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/imageio/png_writer.h"
#include "seil/sensors/simulated_recording.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/registry.h"
#include "seil/teleop/gamepad.h"
#include "seil/teleop/recorder.h"
#include "seil/teleop/window.h"

namespace seil::jobs {
namespace {

nlohmann::json options_json(const TeleopOptions& o, const sim::SimulationConfig& sim, const teleop::RecorderConfig& r) {
  return {{"command", "teleop"},
          {"task", o.task},
          {"out", o.out},
          {"input", o.input},
          {"gamepad_device", o.gamepad_device},
          {"record_input", o.record_input},
          {"record", o.record},
          {"sensor_model", o.sensor_model},
          {"episodes", o.episodes},
          {"seed", o.seed},
          {"camera_resolution", o.camera_resolution},
          {"window", o.window},
          {"screenshot", o.screenshot},
          {"recorder",
           {{"speed_m_per_s", r.speed_m_per_s},
            {"yaw_speed_rad_per_s", r.yaw_speed_rad_per_s},
            {"tick_s", teleop::kTick_s}}},
          {"simulation", sim::simulation_config_json(sim)}};
}

}  // namespace

TeleopSummary run_teleop(const TeleopOptions& options, std::unique_ptr<teleop::InputSource> source) {
  if (options.episodes < 0) {
    throw Error("--episodes must be 0 (until save) or positive, got " + std::to_string(options.episodes));
  }
  if (options.camera_resolution < 16 || options.camera_resolution > 2048) {
    throw Error("--camera-resolution must be in [16, 2048], got " + std::to_string(options.camera_resolution));
  }
  std::unique_ptr<tasks::Task> task = tasks::make_task(options.task);
  const bool live = !source && (options.input == "keyboard" || options.input == "gamepad");
  const char* display = std::getenv("DISPLAY");
  const bool has_display = display != nullptr && *display != '\0';
  if (live && !options.window) {
    throw Error("--no-window needs --input FILE: keyboard and gamepad input need the live view");
  }
  if (live && !has_display) {
    throw Error("seil teleop: no display: DISPLAY is not set, and --input " + options.input +
                " needs the live window (--input FILE replays without one)");
  }
  // Bad input fails before any output: the file is read whole, the gamepad opened.
  if (!source && options.input == "gamepad") {
    source = std::make_unique<teleop::Gamepad>(options.gamepad_device);
  } else if (!source && !live) {
    source = std::make_unique<teleop::ScriptedInput>(options.input);
  }
  if (!options.screenshot.empty() && !(options.window && has_display)) {
    throw Error("--screenshot needs the live window: DISPLAY is not set or --no-window was given");
  }
  const sensors::RecordingRequest record{options.record, options.sensor_model};
  const sensors::SensorModel sensor_model = record.sensor_model();

  sim::SimulationConfig sim_config;
  sim_config.rig = sim::CameraRigConfig::reference(options.camera_resolution);
  const teleop::RecorderConfig recorder_config;
  const nlohmann::json config = options_json(options, sim_config, recorder_config);

  tasks::Environment env(std::move(task), sim_config);
  // A display that cannot be opened is bad input too: found before the folder is touched.
  std::unique_ptr<teleop::Window> window;
  if (options.window && has_display) window = std::make_unique<teleop::Window>(env.sim());

  const OutDirLock lock = lock_out_dir(options.out, "seil teleop");
  const nlohmann::json env_kwargs = {{"task", options.task},
                                     {"seed", options.seed},
                                     {"max_steps", env.max_steps()},
                                     {"source", "teleop"},
                                     {"simulation", sim::simulation_config_json(sim_config)}};
  const std::string path = options.out + "/demos.h5";
  data::DemoWriter writer(path, {{"env_name", options.task}, {"env_kwargs", env_kwargs}}, sim_config.limits,
                          env.sim().xml());

  const std::unique_ptr<sensors::SimulatedRecording> recording = record.open(options.task, sensor_model);

  std::unique_ptr<teleop::InputLog> log;
  if (!options.record_input.empty()) log = std::make_unique<teleop::InputLog>(options.record_input);

  TeleopSummary summary;
  summary.task = options.task;
  teleop::Recorder recorder(env, options.seed, recorder_config);
  recorder.on_kept = [&](const Episode& episode) {
    writer.add(episode);
    if (recording) recording->add(episode);
    summary.steps += static_cast<long>(episode.num_steps());
    summary.task_successes += recorder.task_success() ? 1 : 0;
    spdlog::info("teleop {}: episode {} kept ({} steps, task check {}); {} kept", options.task,
                 recorder.episode_index() + 1, episode.num_steps(), recorder.task_success() ? "holds" : "does not hold",
                 recorder.kept());
  };
  if (window) spdlog::info("teleop {}: keys\n{}", options.task, teleop::Window::key_help());

  Stopwatch clock;
  std::optional<std::string> lost;
  for (long tick = 0; summary.ended.empty(); ++tick) {
    throw_if_interrupted();
    const double now_s = tick * teleop::kTick_s;
    std::vector<teleop::InputEvent> events;
    try {
      if (source) events = source->poll(now_s);
    } catch (const Error& e) {
      lost = e.what();
      summary.ended = "device_lost";
      break;
    }
    if (window) {
      for (const teleop::InputEvent& e : window->poll(now_s)) {
        // With a gamepad or a file driving, the window's keys only end the session.
        if (!source || e.kind == teleop::EventKind::kSave) events.push_back(e);
      }
    }
    for (const teleop::InputEvent& event : events) {
      if (log) log->write(event);
      const teleop::RecorderSignal signal = recorder.apply(event);
      if (signal == teleop::RecorderSignal::kStepRefused) {
        spdlog::warn("teleop {}: step limit ({}) reached: mark the episode a success or abandon it", options.task,
                     env.max_steps());
      } else if (signal == teleop::RecorderSignal::kAbandoned) {
        spdlog::info("teleop {}: episode abandoned", options.task);
      } else if (signal == teleop::RecorderSignal::kSave) {
        summary.ended = "save";
        break;
      }
      if (options.episodes > 0 && recorder.kept() >= options.episodes) {
        summary.ended = "episodes";
        break;
      }
    }
    if (!summary.ended.empty()) break;
    recorder.advance(teleop::kTick_s);
    // A replay redraws only when its input changed something: it does not wait for anyone.
    if (window && (live || !events.empty())) window->draw(recorder);
    if (source && source->finished() && !live) summary.ended = "input_end";
    if (live) {
      const double ahead_s = (tick + 1) * teleop::kTick_s - clock.seconds();
      if (ahead_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead_s));
    }
  }
  if (window && !options.screenshot.empty()) {
    imageio::write_png(options.screenshot, window->screenshot(recorder));
  }

  summary.episodes = recorder.kept();
  summary.abandoned = recorder.abandoned();
  summary.seconds = clock.seconds();
  const int open_steps = static_cast<int>(recorder.episode().num_steps());
  if (summary.episodes > 0) {
    writer.finish();
    summary.file = path;
    if (recording) {
      recording->finish();
      summary.recording = options.record;
    }
  }
  data::write_json(options.out + "/config.json", config);
  data::write_json(options.out + "/summary.json", summary);
  const std::string kept_text = std::to_string(summary.episodes) + " episodes kept" +
                                (summary.file.empty() ? " (no demos.h5 written)" : " in " + path);
  if (lost) {
    throw Error(*lost + "; the open episode (" + std::to_string(open_steps) + " steps) is not saved, " + kept_text);
  }
  if (open_steps > 0) spdlog::warn("teleop {}: the open episode ({} steps) was not kept", options.task, open_steps);
  spdlog::info("teleop {}: {} ({} abandoned), {:.1f} s", options.task, kept_text, summary.abandoned, summary.seconds);
  return summary;
}

}  // namespace seil::jobs
