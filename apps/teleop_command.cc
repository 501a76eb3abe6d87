#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/teleop.h"

namespace seil::app {

void add_teleop_command(CLI::App& app) {
  auto options = std::make_shared<jobs::TeleopOptions>();
  CLI::App* cmd = app.add_subcommand("teleop", "demonstrate a task by hand in a live view, into OUT/demos.h5");
  cmd->add_option("--task", options->task, "task name")->capture_default_str();
  cmd->add_option("--out", options->out, "output folder")->required();
  cmd->add_option("--input", options->input, "keyboard, gamepad, or a scripted-input file to replay")
      ->capture_default_str();
  cmd->add_option("--gamepad-device", options->gamepad_device, "evdev node of the gamepad (default: the first found)");
  cmd->add_option("--record-input", options->record_input,
                  "write every input event to this file (a replayable script)");
  add_record_flags(cmd, &options->record, &options->sensor_model);
  cmd->add_option("--episodes", options->episodes, "stop once this many episodes are kept (0: at save)")
      ->capture_default_str()
      ->check(at_least(0));
  cmd->add_option("--seed", options->seed, "seed of the initial states")->capture_default_str()->check(seed_value());
  cmd->add_option("--camera-resolution", options->camera_resolution, "pixels per side of each depth camera")
      ->capture_default_str()
      ->check(int_in(16, 2048));
  cmd->add_flag("!--no-window", options->window, "no live view (scripted input only)");
  cmd->add_option("--screenshot", options->screenshot, "write a PNG of the window as the session ends");
  cmd->callback([options] { jobs::run_teleop(*options); });
}

}  // namespace seil::app
