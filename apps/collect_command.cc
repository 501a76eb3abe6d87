#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/collect.h"

namespace seil::app {

void add_collect_command(CLI::App& app) {
  auto options = std::make_shared<jobs::CollectOptions>();
  CLI::App* cmd = app.add_subcommand("collect", "collect expert demonstrations into OUT/demos.h5");
  cmd->add_option("--task", options->task, "task name")->capture_default_str();
  cmd->add_option("--episodes", options->episodes, "successful demonstrations to keep")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--seed", options->seed, "seed of the initial states")->capture_default_str()->check(seed_value());
  cmd->add_option("--out", options->out, "output folder")->required();
  cmd->add_flag("--video", options->video, "write an animated GIF per episode under OUT/videos");
  cmd->add_option("--camera-resolution", options->camera_resolution, "pixels per side of each depth camera")
      ->capture_default_str()
      ->check(int_in(16, 2048));
  cmd->add_option("--max-attempts", options->max_attempts, "expert episodes to try at most (0: 2 N + 10)")
      ->capture_default_str()
      ->check(at_least(0));
  cmd->add_option("--workers", options->workers, "expert episodes run in parallel threads (0: one per hardware thread)")
      ->capture_default_str()
      ->check(int_in(0, 1024));
  add_record_flags(cmd, &options->record, &options->sensor_model);
  cmd->callback([options] { jobs::run_collect(*options); });
}

void add_record_flags(CLI::App* cmd, std::string* record, std::string* sensor_model) {
  cmd->add_option("--record", *record,
                  "also write the kept episodes in the recording format of a robot into this folder (docs/robot.md)");
  cmd->add_option(
         "--sensor-model", *sensor_model,
         "sensor_model.json: the depth noise, edge dropout and quantisation of --record (default: its defaults)")
      ->needs("--record")
      ->check(CLI::ExistingFile);
}

}  // namespace seil::app
