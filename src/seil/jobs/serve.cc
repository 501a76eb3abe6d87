#include "seil/jobs/serve.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <thread>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/nn/precision.h"
#include "seil/serve/policy_server.h"
#include "seil/serve/policy_service.h"
#include "seil/train/checkpoint.h"

namespace seil::jobs {

void run_serve(const ServeOptions& o) {
  if (o.cameras.empty() != o.workspace.empty())
    throw Error("serve: --cameras and --workspace go together (the calibration of the robot's cameras)");
  std::optional<sensors::SensorFusion> fusion;
  if (!o.cameras.empty())
    fusion.emplace(sensors::read_cameras_file(o.cameras), sensors::read_workspace_file(o.workspace));
  torch::set_num_threads(2);
  const torch::Device device = nn::usable_device(o.device, "serve --device");
  const serve::PolicyService service(train::load_checkpoint(o.checkpoint, device), std::move(fusion), device);
  serve::ServerOptions server_options;
  server_options.host = o.host;
  server_options.port = o.port;
  server_options.max_message_bytes = static_cast<std::size_t>(o.max_message_mb) << 20;
  server_options.max_connections = o.max_connections;
  serve::PolicyServer server(service, server_options);
  server.start();
  spdlog::info("seil serve: {} policy for {} ({} protocol), {} input; listening on ws://{}:{}",
               service.metadata()["method"].get<std::string>(), service.metadata()["task"].get<std::string>(),
               service.metadata()["protocol"].get<std::string>(), o.cameras.empty() ? "cloud" : "cloud or depth",
               o.host, server.port());
  while (!interrupt_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  const serve::ServerStats s = server.stats();
  spdlog::info(
      "seil serve: stopped after {} requests ({} errors; connections refused {}, closed for requests unanswered {}, "
      "for replies unread {})",
      s.requests, s.errors, s.refused, s.dropped_pending, s.dropped_unread);
}

}  // namespace seil::jobs
