#pragma once
// `seil serve --checkpoint CKPT [--host H] [--port P] [--cameras cameras.json --workspace
//  workspace.json]`: the policy served over a websocket (serve/policy_server.h) until Ctrl-C or
// SIGTERM. With the robot's calibration, requests may carry depth images, fused as `seil import`
// fuses them, and their poses are in the robot's base frame.
#include <cstddef>
#include <string>

namespace seil::jobs {

struct ServeOptions {
  std::string checkpoint;
  std::string host = "127.0.0.1";
  int port = 8000;        // 0: a free port (the log line "listening on ws://HOST:PORT" names it)
  std::string cameras;    // cameras.json (with --workspace)
  std::string workspace;  // workspace.json (with --cameras)
  std::string device = "cpu";
  int max_message_mb = 16;
  int max_connections = 256;
};

void run_serve(const ServeOptions& options);

}  // namespace seil::jobs
