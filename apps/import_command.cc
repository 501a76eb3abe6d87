#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "seil/jobs/import.h"

namespace seil::app {

void add_import_command(CLI::App& app) {
  auto options = std::make_shared<jobs::ImportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import", "fuse a recording of real (or simulated) episodes into OUT/demos.h5 (docs/robot.md)");
  cmd->add_option("--recording", options->recording, "the recording's folder")->required();
  cmd->add_option("--cameras", options->cameras, "the camera calibration, cameras.json")->required();
  cmd->add_option("--workspace", options->workspace, "the workspace, workspace.json")->required();
  cmd->add_option("--out", options->out, "output folder")->required();
  cmd->callback([options] { jobs::run_import(*options); });
}

}  // namespace seil::app
