#include "seil/jobs/eval.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/eval/evaluator.h"
#include "seil/eval/policy_runner.h"
#include "seil/nn/precision.h"
#include "seil/serve/policy_client.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/episode_workers.h"
#include "seil/tasks/registry.h"
#include "seil/train/checkpoint.h"
#include "seil/viz/episode_video.h"

namespace seil::jobs {
namespace {

// One connection per evaluation worker thread (a client is one request at a time).
class ServerPolicy {
 public:
  explicit ServerPolicy(std::string url) : url_(std::move(url)), first_(client()) {}

  const nlohmann::json& metadata() const { return first_->metadata(); }
  serve::PolicyClient* client() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::unique_ptr<serve::PolicyClient>& c = clients_[std::this_thread::get_id()];
    if (!c) c = std::make_unique<serve::PolicyClient>(url_);
    return c.get();
  }

  Action act(const serve::Request& request) {
    const std::string bytes = serve::encode_request(request);
    const Stopwatch clock;
    const serve::Reply reply = client()->infer_encoded(bytes);
    const double ms = 1e3 * clock.seconds();
    std::lock_guard<std::mutex> lock(mutex_);
    ++requests_;
    bytes_ += static_cast<double>(bytes.size());
    round_trip_ms_ += ms;
    server_ms_ += reply.timing.total_ms;
    return reply.action;
  }
  // One line on what the requests cost, for choosing what a simulated robot sends.
  std::string traffic() const {
    if (requests_ == 0) return "no requests";
    return fmt::format("{} requests of {:.0f} kB on average, {:.2f} ms round trip ({:.2f} ms in the server)", requests_,
                       bytes_ / requests_ / 1e3, round_trip_ms_ / requests_, server_ms_ / requests_);
  }

 private:
  std::string url_;
  std::mutex mutex_;
  std::map<std::thread::id, std::unique_ptr<serve::PolicyClient>> clients_;
  serve::PolicyClient* first_;
  long requests_ = 0;
  double bytes_ = 0.0, round_trip_ms_ = 0.0, server_ms_ = 0.0;
};

// What the policy saw of the robot and what it answered, one row per step (OUT/trace.csv).
struct TracedStep {
  RobotState robot;
  Action action;
};
// An episode runs in one worker thread from start to end, so each thread gathers its own.
thread_local std::vector<TracedStep> episode_trace;

std::string trace_csv(const std::vector<std::vector<TracedStep>>& episodes, const std::vector<std::uint64_t>& seeds) {
  std::string out = "episode,seed,step,x_m,y_m,z_m,yaw_rad,opening,holding,p_open,dx_m,dy_m,dz_m,dyaw_rad\n";
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    for (std::size_t t = 0; t < episodes[e].size(); ++t) {
      const RobotState& r = episodes[e][t].robot;
      const Action& a = episodes[e][t].action;
      out += fmt::format("{},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{:.4f},{:d},{:.4f},{:.5f},{:.5f},{:.5f},{:.5f}\n", e,
                         seeds[e], t, r.pose.x, r.pose.y, r.pose.z, r.pose.yaw, r.opening, r.holding ? 1 : 0, a.p_open,
                         a.dx, a.dy, a.dz, a.dyaw);
    }
  }
  return out;
}

}  // namespace

EvalSummary run_eval(const EvalRunOptions& o) {
  if (o.episodes <= 0) throw Error("--episodes must be positive, got " + std::to_string(o.episodes));
  const bool random = o.policy == "random";
  if (!o.policy.empty() && !random) throw Error("--policy must be 'random', got '" + o.policy + "'");
  const bool served = !o.server.empty();
  if (int(random) + int(!o.checkpoint.empty()) + int(served) != 1)
    throw Error("eval needs exactly one of --checkpoint FILE, --policy random or --server ws://HOST:PORT");
  if (random && o.task.empty()) throw Error("eval --policy random needs --task T");
  if (served && !o.task.empty()) throw Error("eval --server: the task is the served policy's; drop --task");
  if (o.workers < 0)
    throw Error("--workers must be 0 (one per hardware thread) or positive, got " + std::to_string(o.workers));

  std::optional<train::LoadedCheckpoint> checkpoint;
  std::string task = o.task;
  sim::SimulationConfig sim_config;
  eval::EvalOptions options;
  options.episodes = o.episodes;
  options.seed = o.seed;
  std::unique_ptr<ServerPolicy> server;
  FusionOptions server_fusion;
  if (served) {
    server = std::make_unique<ServerPolicy>(o.server);
    const nlohmann::json& m = server->metadata();
    if (m.value("frame", "") != "world")
      throw Error("eval --server: " + o.server +
                  " takes requests in the robot's base frame (it was started with "
                  "--cameras and --workspace); the simulator needs a server without them");
    task = m.at("task").get<std::string>();
    if (!m.at("simulation").is_null() && !m.at("simulation").empty())
      sim_config = sim::simulation_config_from_json(m.at("simulation"), o.server);
    for (const auto& seed : m.at("demo_seeds")) options.excluded_seeds.insert(seed.get<std::uint64_t>());
    server_fusion.drop_gripper = m.at("fusion").at("drop_gripper").get<bool>();
    server_fusion.max_height_m = m.at("fusion").at("max_height_m").get<double>();
  } else if (!random) {
    torch::set_num_threads(2);
    checkpoint = train::load_checkpoint(o.checkpoint, nn::usable_device(o.device, "eval --device"));
    task = checkpoint->meta.task;
    if (!checkpoint->meta.simulation.empty()) {
      sim_config = sim::simulation_config_from_json(checkpoint->meta.simulation, o.checkpoint);
    }
    // Never evaluate on a demonstrated initial state.
    const std::vector<std::uint64_t>& seeds = checkpoint->meta.demo_seeds;
    if (!seeds.empty()) {
      options.excluded_seeds.insert(seeds.begin(), seeds.end());
    } else if (!checkpoint->meta.data.empty() && std::filesystem::exists(checkpoint->meta.data)) {
      const std::vector<std::uint64_t> in_file =
          data::read_demo_header(checkpoint->meta.data).seeds;  // an older checkpoint
      options.excluded_seeds.insert(in_file.begin(), in_file.end());
    } else {
      spdlog::warn(
          "eval: {} records neither its demonstrations' seeds nor a file at hand ({}): their initial "
          "states cannot be skipped",
          o.checkpoint, checkpoint->meta.data.empty() ? "not recorded" : checkpoint->meta.data);
    }
  }
  tasks::Environment env(tasks::make_task(task), sim_config);
  env.set_max_steps(o.max_steps);
  const OutDirLock lock = lock_out_dir(o.out, "seil eval");
  data::write_json(o.out + "/config.json", {{"command", "eval"},
                                            {"checkpoint", o.checkpoint},
                                            {"policy", random   ? "random"
                                                       : served ? "server"
                                                                : "checkpoint"},
                                            {"server", o.server},
                                            {"task", task},
                                            {"episodes", o.episodes},
                                            {"seed", o.seed},
                                            {"video", o.video},
                                            {"trace", o.trace},
                                            {"device", o.device},
                                            {"workers", o.workers},
                                            {"max_steps", env.max_steps()},
                                            {"simulation", sim::simulation_config_json(sim_config)}});

  tasks::PolicyFn policy;
  std::unique_ptr<eval::PolicyRunner> runner;
  if (random) {
    policy = tasks::random_policy(o.seed, sim_config.limits);
  } else if (served) {
    // What a robot has: the cloud its cameras fuse to, its pose, opening and holding flag.
    policy = [&server, server_fusion](const Observation& obs) {
      serve::Request r;
      r.robot = obs.robot;
      r.cloud = state_cloud(obs, server_fusion);
      return server->act(r);
    };
    options.on_episode_start = [&server](std::uint64_t seed) { server->client()->episode_start(seed); };
  } else {
    checkpoint->policy->eval();
    const train::TrainConfig& c = checkpoint->meta.config;
    runner = std::make_unique<eval::PolicyRunner>(checkpoint->policy, c.buffer.observation, c.buffer.fusion,
                                                  checkpoint->meta.limits, torch::Device(o.device), c.precision);
    policy = [&runner](const Observation& obs) { return (*runner)(obs); };
    options.on_episode_start = [&runner](std::uint64_t seed) { runner->begin_episode(seed); };
  }
  if (o.trace) {
    policy = [inner = std::move(policy)](const Observation& obs) {
      const Action a = inner(obs);
      episode_trace.push_back({obs.robot, a});
      return a;
    };
  }
  std::vector<std::vector<TracedStep>> traces(o.trace ? o.episodes : 0);
  // The random floor draws from one stream across episodes and a video follows one
  // simulation: both need a single worker.
  const int workers = random || o.video ? 1 : tasks::worker_count(o.workers, o.episodes);
  const tasks::EnvironmentPool envs(env, workers);
  std::unique_ptr<viz::EpisodeVideo> video;
  if (o.video) {
    video = std::make_unique<viz::EpisodeVideo>(env.sim(), o.out + "/videos");
    options.on_step = [&video](const sim::Simulation& sim) { video->add_frame(sim); };
  }
  Stopwatch clock;
  int finished = 0;
  options.on_episode = [&](int index, const Episode& e) {
    if (video) video->finish_episode(index, e.success);
    if (o.trace) traces[index] = std::exchange(episode_trace, {});
    ++finished;
    spdlog::info("eval {}: episode {} ({}/{} done) {} in {} steps, {:.0f} s", task, index + 1, finished, o.episodes,
                 e.success ? "succeeded" : "failed", e.num_steps(), clock.seconds());
    throw_if_interrupted();
  };
  const eval::EvalResult r = eval::evaluate(envs.envs(), policy, options);
  EvalSummary summary{task, r.episodes, r.successes, r.success_rate, r.mean_steps, r.seconds, {}};
  for (int i = 0; i < r.episodes; ++i)
    summary.per_episode.push_back({r.seeds[i], static_cast<bool>(r.success[i]), r.steps[i]});
  data::write_json(o.out + "/summary.json", summary);
  if (o.trace) write_file_atomically(o.out + "/trace.csv", trace_csv(traces, r.seeds));
  if (server) spdlog::info("eval {} through {}: {}", task, o.server, server->traffic());
  spdlog::info("eval {}: {}/{} successes ({:.0f} %)", task, r.successes, r.episodes, 100 * r.success_rate);
  return summary;
}

}  // namespace seil::jobs
