#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/serve.h"

namespace seil::app {

void add_serve_command(CLI::App& app) {
  auto o = std::make_shared<jobs::ServeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "serve", "serve a policy over a websocket in openpi's convention until Ctrl-C (docs/robot.md, Serving)");
  cmd->add_option("--checkpoint", o->checkpoint, "a checkpoint written by seil train")->required();
  cmd->add_option("--host", o->host, "address to listen on")->capture_default_str();
  cmd->add_option("--port", o->port, "port (0: a free one, named in the log)")
      ->capture_default_str()
      ->check(int_in(0, 65535));
  cmd->add_option("--cameras", o->cameras, "cameras.json: accept depth images of these cameras (with --workspace)");
  cmd->add_option("--workspace", o->workspace, "workspace.json, with --cameras");
  cmd->add_option("--device", o->device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--max-message-mb", o->max_message_mb, "a larger request closes its connection")
      ->capture_default_str()
      ->check(int_in(1, 1024));
  cmd->add_option("--max-connections", o->max_connections, "more clients are refused (HTTP 503)")
      ->capture_default_str()
      ->check(int_in(1, 65536));
  cmd->callback([o] { jobs::run_serve(*o); });
}

}  // namespace seil::app
