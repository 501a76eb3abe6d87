#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "command_runner.h"
#include "seil/eval/evaluator.h"
#include "seil/eval/policy_runner.h"
#include "seil/jobs/eval.h"
#include "seil/sensors/synthetic_scene.h"
#include "seil/serve/policy_client.h"
#include "seil/serve/policy_server.h"
#include "seil/serve/policy_service.h"
#include "seil/tasks/registry.h"
#include "serve_test_support.h"

namespace seil {
namespace {

using serve::PolicyClient;
using serve::PolicyServer;
using serve::PolicyService;
using serve::Reply;
using serve::Request;
using serve::ServerOptions;

std::string url(const PolicyServer& server) { return "ws://127.0.0.1:" + std::to_string(server.port()); }

ServerOptions test_options() {
  ServerOptions o;
  o.port = 0;
  return o;
}

// The same policy in this process, as the evaluator calls it.
Action in_process(const PointCloud& cloud, const RobotState& robot) {
  static const train::LoadedCheckpoint checkpoint = [] {
    train::LoadedCheckpoint c = train::load_checkpoint(test::random_checkpoint(), torch::kCPU);
    c.policy->eval();
    return c;
  }();
  const train::TrainConfig& c = checkpoint.meta.config;
  const eval::PolicyRunner runner(checkpoint.policy, c.buffer.observation, c.buffer.fusion, checkpoint.meta.limits,
                                  torch::kCPU, c.precision);
  return runner.act(cloud, robot);
}

void expect_same(const Action& a, const Action& b) {
  EXPECT_EQ(a.p_open, b.p_open);
  EXPECT_EQ(a.dx, b.dx);
  EXPECT_EQ(a.dy, b.dy);
  EXPECT_EQ(a.dz, b.dz);
  EXPECT_EQ(a.dyaw, b.dyaw);
}

struct Served {
  PolicyService service;
  PolicyServer server;
  explicit Served(ServerOptions o = test_options(), std::optional<sensors::SensorFusion> fusion = std::nullopt)
      : service(train::load_checkpoint(test::random_checkpoint(), torch::kCPU), std::move(fusion), torch::kCPU),
        server(service, o) {
    server.start();
  }
};

// Waits (bounded) for the server to forget closed connections.
void wait_for_connections(const PolicyServer& server, int n) {
  for (int i = 0; i < 100 && server.stats().connections != n; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(server.stats().connections, n);
}

TEST(PolicyServer, SendsMetadataAnswersHealthzAndActsAsTheInProcessRunner) {
  Served s;
  PolicyClient client(url(s.server));
  EXPECT_EQ(client.metadata()["task"], "block_stacking");
  EXPECT_EQ(client.metadata()["method"], "cnn_bc");
  EXPECT_EQ(client.metadata()["frame"], "world");
  EXPECT_EQ(client.metadata()["observation"]["size_px"], 32);

  const std::string health = test::http_get(s.server.port(), "/healthz");
  EXPECT_NE(health.find("200"), std::string::npos) << health;
  EXPECT_NE(health.find("ok"), std::string::npos) << health;
  EXPECT_NE(test::http_get(s.server.port(), "/other").find("404"), std::string::npos);

  for (const double block_y : {0.05, -0.1}) {
    const Request r = test::cloud_request(block_y);
    const Reply reply = client.infer(r);
    expect_same(reply.action, in_process(r.cloud, r.robot));
    const NormalizedAction u = normalize(reply.action, ActionLimits{});
    for (int i = 0; i < 5; ++i) EXPECT_FLOAT_EQ(reply.normalized[i], u[i]);
    EXPECT_GT(reply.timing.policy_ms, 0.0);
    EXPECT_GE(reply.timing.total_ms, reply.timing.policy_ms);
    EXPECT_EQ(reply.timing.fusion_ms, 0.0);
  }
  client.episode_start(3);
}

TEST(PolicyServer, DepthImagesAreFusedAsImportFusesThemInTheBaseFrame) {
  sensors::WorkspaceCalibration w;
  w.crop = {{-0.727, -0.327}, {-0.205, 0.195}, {-0.095, 0.225}};
  w.table_height = -0.075;
  w.outliers.neighbours = 8;
  sensors::CameraSet cameras;
  const Eigen::Vector3d target_B(-0.527, -0.005, -0.075);
  cameras.cameras.push_back(sensors::look_at_camera("left", 80, 60, 58.0, {-0.527, 0.55, 0.55}, target_B));
  cameras.cameras.push_back(sensors::look_at_camera("right", 64, 48, 58.0, {-0.527, -0.56, 0.55}, target_B));
  const sensors::SensorFusion fusion(cameras, w);
  Served s(test_options(), sensors::SensorFusion(cameras, w));
  PolicyClient client(url(s.server));
  EXPECT_EQ(client.metadata()["frame"], "base");
  ASSERT_EQ(client.metadata()["cameras"].size(), 2u);
  EXPECT_EQ(client.metadata()["cameras"][1]["width"], 64);

  sensors::SyntheticScene scene;
  scene.boxes = {Eigen::AlignedBox3d(Eigen::Vector3d(0.40, -0.1, 0.0), Eigen::Vector3d(0.45, -0.05, 0.05))};
  Request r;
  r.robot = RobotState{Pose{-0.5, 0.01, 0.05, 0.2}, 0.7, false};  // base frame
  for (int c = 0; c < 2; ++c)
    r.depth.emplace_back(cameras.cameras[c].name, sensors::render_depth(scene, fusion.deprojector(c)));
  const Reply reply = client.infer(r);
  const RobotState robot_W = fusion.to_world(r.robot);
  expect_same(reply.action, in_process(fusion.fuse({r.depth[0].second, r.depth[1].second}, robot_W), robot_W));
  EXPECT_GT(reply.timing.fusion_ms, 0.0);

  // A cloud in the base frame is shifted into the world frame as the images' cloud is.
  Request c;
  c.robot = r.robot;
  c.cloud = test::table_cloud();
  PointCloud c_W = c.cloud;
  for (Eigen::Vector3f& p : c.cloud.p_W) p = fusion.X_WB().inverse().cast<float>() * p;
  for (std::size_t i = 0; i < c.cloud.size(); ++i) c_W.p_W[i] = fusion.X_WB().cast<float>() * c.cloud.p_W[i];
  expect_same(client.infer(c).action, in_process(c_W, robot_W));

  const auto error_of = [&client](const Request& bad) {
    try {
      client.infer(bad);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Request wrong_size = r;
  wrong_size.depth[1].second = sensors::render_depth(scene, fusion.deprojector(0));
  EXPECT_EQ(error_of(wrong_size), "policy server: field 'depth/right': expected shape (48, 64), got (60, 80)");
  Request missing = r;
  missing.depth.pop_back();
  EXPECT_EQ(error_of(missing), "policy server: field 'depth/right': missing");
  Request extra = r;
  extra.depth.emplace_back("top", r.depth[0].second);
  EXPECT_EQ(error_of(extra), "policy server: field 'depth/top': no such camera in cameras.json");
  expect_same(client.infer(r).action, reply.action);
}

// Every malformed request gets a text reply naming its field; the connection, and every other,
// goes on with unchanged answers.
TEST(PolicyServer, BadRequestsGetAnErrorNamingTheFieldAndChangeNoAnswer) {
  Served s;
  PolicyClient client(url(s.server)), other(url(s.server));
  const Request good = test::cloud_request();
  const Action expected = client.infer(good).action;

  const std::string good_bytes = serve::encode_request(good);
  Request nan_pose = good;
  nan_pose.robot.pose.y = std::nan("");
  Request inf_cloud = good;
  inf_cloud.cloud.p_W[7].z() = INFINITY;
  Request wide_open = good;
  wide_open.robot.opening = 1.5;
  struct Case {
    std::string bytes, error;
  };
  const auto without = [&good](const std::string& key) {
    auto f = test::request_fields(good);
    for (auto it = f.begin(); it != f.end(); ++it)
      if (it->first == key) {
        f.erase(it);
        break;
      }
    return test::pack_fields(f);
  };
  const auto with = [&good](const std::string& key, test::FieldWriter w) {
    auto f = test::request_fields(good);
    bool found = false;
    for (auto& e : f)
      if (e.first == key) e.second = w, found = true;
    if (!found) f.emplace_back(key, w);
    return test::pack_fields(f);
  };
  const std::vector<float> xyz(good.cloud.size() * 3, 0.1f);
  const std::vector<Case> cases = {
      {"\xc1 garbage", "request: not msgpack"},
      {good_bytes.substr(0, good_bytes.size() / 2), "request: not msgpack: the message ends inside a value"},
      {good_bytes + "\x01", "request: not msgpack: 1 bytes after the first value"},
      {"\x93\x01\x02\x03", "request: expected a map, got an array"},
      {without("holding"), "field 'holding': missing"},
      {with("colour", [](test::Packer& p) { p.pack(1); }), "field 'colour': unknown key"},
      {with("cloud",
            [&](test::Packer& p) {
              test::pack_ndarray(p, xyz.data(), xyz.size() * 4, "<i4", {xyz.size() / 3, 3});
            }),
       "field 'cloud/dtype': expected '<f4' or '<f8', got '<i4'"},
      {with("cloud", [&](test::Packer& p) { test::pack_ndarray(p, xyz.data(), xyz.size() * 4, "<f4", {xyz.size()}); }),
       "field 'cloud': expected shape (N, 3) with N >= 1, got (" + std::to_string(xyz.size()) + ",)"},
      {with("cloud",
            [&](test::Packer& p) {
              test::pack_ndarray(p, xyz.data(), 100, "<f4", {xyz.size() / 3, 3});
            }),
       "field 'cloud': 100 bytes of data for shape"},
      {with("pose", [](test::Packer& p) { p.pack(std::string("here")); }), "field 'pose': expected a numpy array"},
      {with("holding", [](test::Packer& p) { p.pack(1); }), "field 'holding': expected a boolean, got an integer"},
      {serve::encode_request(nan_pose), "field 'pose': element 1 is not finite"},
      {serve::encode_request(inf_cloud), "field 'cloud': point 7 is not finite"},
      {serve::encode_request(wide_open), "field 'opening': expected an open ratio in [0, 1], got 1.5"},
  };
  for (const Case& c : cases) {
    try {
      client.infer_encoded(c.bytes);
      ADD_FAILURE() << "no error for " << c.error;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.error), std::string::npos) << e.what();
    }
    expect_same(client.infer(good).action, expected);
    expect_same(other.infer(good).action, expected);
  }
  EXPECT_EQ(s.server.stats().errors, cases.size());
}

TEST(PolicyServer, AMessageAboveTheLimitClosesItsConnectionOnly) {
  ServerOptions o = test_options();
  o.max_message_bytes = 256 << 10;
  Served s(o);
  PolicyClient other(url(s.server));
  const Request good = test::cloud_request();
  const Action expected = other.infer(good).action;
  {
    PolicyClient big(url(s.server));
    Request r = good;
    while (r.cloud.size() * 12 < (300u << 10)) r.cloud.push_back(r.cloud.p_W[0], kSegmentUnlabelled);
    try {
      big.infer(r);
      ADD_FAILURE() << "a message above the limit was answered";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("connection closed"), std::string::npos) << e.what();
    }
  }
  expect_same(other.infer(good).action, expected);
  wait_for_connections(s.server, 1);
}

TEST(PolicyServer, ClientsThatDisconnectMidMessageOrFloodRequestsAreDroppedAndOthersServed) {
  ServerOptions o = test_options();
  o.max_unread_bytes = 16 << 10;
  o.socket_send_buffer = 16 << 10;
  Served s(o);
  PolicyClient other(url(s.server));
  const Request good = test::cloud_request();
  const Action expected = other.infer(good).action;

  // Announces a 100 kB frame, sends a tenth of it, hangs up.
  for (int k = 0; k < 5; ++k) {
    const int fd = test::raw_websocket(s.server.port());
    ASSERT_GE(fd, 0);
    const std::string bytes = serve::encode_request(good);
    ASSERT_TRUE(test::send_all(fd, test::frame_header(100000) + bytes.substr(0, 10000)));
    ::close(fd);
  }
  expect_same(other.infer(good).action, expected);

  // Sends requests one after another and never reads a reply: the server stops it once its
  // unread replies pass the bound, or (sent faster than the model answers) once it has too many
  // requests unanswered.
  Request tiny = good;
  tiny.cloud.p_W.resize(64);
  tiny.cloud.segments.resize(64);
  const std::string request = test::frame(serve::encode_request(tiny));
  const auto never_reads = [&](std::chrono::milliseconds pause) {
    const int fd = test::raw_websocket(s.server.port(), 4096);
    bool cut = fd < 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!cut && std::chrono::steady_clock::now() < deadline) {
      cut = !test::send_all(fd, request);
      std::this_thread::sleep_for(pause);
    }
    ::close(fd);
    return cut;
  };
  EXPECT_TRUE(never_reads(std::chrono::milliseconds(0))) << "the server kept a client that floods it";
  EXPECT_EQ(s.server.stats().dropped_pending, 1u);
  expect_same(other.infer(good).action, expected);
  expect_same(other.infer(good).action, expected);
  wait_for_connections(s.server, 1);
  EXPECT_EQ(s.server.stats().queued_bytes, 0u);
}

TEST(PolicyServer, AClientThatNeverReadsItsRepliesIsDropped) {
  ServerOptions o = test_options();
  o.max_unread_bytes = 16 << 10;
  o.socket_send_buffer = 16 << 10;
  o.max_pending = 1 << 20;  // only the unread replies can stop it
  Served s(o);
  PolicyClient other(url(s.server));
  const Request good = test::cloud_request();
  const Action expected = other.infer(good).action;
  Request tiny = good;
  tiny.cloud.p_W.resize(64);
  tiny.cloud.segments.resize(64);
  const std::string request = test::frame(serve::encode_request(tiny));
  const int fd = test::raw_websocket(s.server.port(), 4096);
  ASSERT_GE(fd, 0);
  bool cut = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!cut && std::chrono::steady_clock::now() < deadline) {
    // As fast as the model answers, so that the replies pile up quickly.
    while (s.server.stats().queued_bytes > (32u << 10)) std::this_thread::sleep_for(std::chrono::microseconds(100));
    cut = !test::send_all(fd, request);
  }
  ::close(fd);
  EXPECT_TRUE(cut) << "the server kept a client that never reads";
  EXPECT_EQ(s.server.stats().dropped_unread, 1u);
  expect_same(other.infer(good).action, expected);
  wait_for_connections(s.server, 1);
  EXPECT_EQ(s.server.stats().queued_bytes, 0u);
}

TEST(PolicyServer, ServesAHundredClientsAtOnceAndRefusesBeyondItsLimit) {
  ServerOptions o = test_options();
  o.max_connections = 100;
  Served s(o);
  const Request good = test::cloud_request();
  const Action expected = in_process(good.cloud, good.robot);
  std::vector<std::unique_ptr<PolicyClient>> clients;
  for (int i = 0; i < 100; ++i) clients.push_back(std::make_unique<PolicyClient>(url(s.server)));
  std::vector<std::thread> threads;
  std::vector<Action> answers(clients.size());
  for (std::size_t i = 0; i < clients.size(); ++i)
    threads.emplace_back([&, i] { answers[i] = clients[i]->infer(good).action; });
  for (std::thread& t : threads) t.join();
  for (const Action& a : answers) expect_same(a, expected);
  EXPECT_EQ(s.server.stats().connections, 100);
  EXPECT_THROW(PolicyClient(url(s.server), 5.0), Error);
  EXPECT_EQ(s.server.stats().refused, 1u);
  clients.clear();
  wait_for_connections(s.server, 0);
  PolicyClient again(url(s.server));
  expect_same(again.infer(good).action, expected);
}

TEST(PolicyServer, ThePythonExampleClientGetsTheSameAnswers) {
  Served s;
  const std::string log = std::string(SEIL_TEST_TMP) + "/serve_python_client.log";
  const test::CommandResult r = test::run_shell(
      "/usr/bin/python3 " SEIL_SOURCE_DIR "/examples/policy_client.py --steps 2 --bad-request --url " + url(s.server),
      log);
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.err);
  std::string line;
  std::vector<nlohmann::json> out;
  while (std::getline(lines, line))
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(out.size(), 4u) << r.err;
  EXPECT_EQ(out[0]["metadata"]["task"], "block_stacking");
  const Request same = test::cloud_request();
  const Action a = in_process(same.cloud, same.robot);
  for (int k = 1; k <= 2; ++k) {
    const std::vector<double> got = out[k]["action"];
    EXPECT_EQ(got, (std::vector<double>{a.p_open, a.dx, a.dy, a.dz, a.dyaw}));
    EXPECT_GT(out[k]["server_timing"]["total_ms"].get<double>(), 0.0);
  }
  EXPECT_EQ(out[3]["error"], "field 'pose': expected shape (4,) (x, y, z, yaw), got (2,)");
}

// The simulator as the robot, sending only what a robot has: every action of every episode is the
// in-process evaluation's.
TEST(PolicyServer, EpisodesThroughTheServerAreTheInProcessEpisodes) {
  Served s;
  PolicyClient client(url(s.server));
  sim::SimulationConfig sim;
  sim.rig = sim::CameraRigConfig::reference(64);  // the checkpoint's
  tasks::Environment env(tasks::make_task("block_stacking"), sim);
  eval::EvalOptions o;
  o.episodes = 2;
  o.seed = 17;
  const auto run = [&](const tasks::PolicyFn& policy) {
    std::vector<Episode> episodes;
    o.on_episode = [&episodes](int, const Episode& e) { episodes.push_back(e); };
    eval::evaluate(env, policy, o);
    return episodes;
  };
  FusionOptions fusion;  // as the policy was trained, which the metadata tells a simulator
  fusion.drop_gripper = client.metadata()["fusion"]["drop_gripper"];
  fusion.max_height_m = client.metadata()["fusion"]["max_height_m"];
  const std::vector<Episode> local =
      run([&](const Observation& obs) { return in_process(state_cloud(obs, fusion), obs.robot); });
  const std::vector<Episode> served = run([&](const Observation& obs) {
    Request r;
    r.robot = obs.robot;
    r.cloud = state_cloud(obs, fusion);
    return client.infer(r).action;
  });
  ASSERT_EQ(local.size(), served.size());
  for (std::size_t e = 0; e < local.size(); ++e) {
    EXPECT_EQ(local[e].success, served[e].success);
    ASSERT_EQ(local[e].actions.size(), served[e].actions.size());
    for (std::size_t t = 0; t < local[e].actions.size(); ++t) expect_same(local[e].actions[t], served[e].actions[t]);
  }
}

TEST(PolicyServer, SeilServeCommandServesUntilInterrupted) {
  const std::string log = std::string(SEIL_TEST_TMP) + "/serve_command.log";
  const pid_t pid =
      test::start_shell(std::string(SEIL_BINARY) + " serve --port 0 --checkpoint " + test::random_checkpoint(), log);
  int port = -1;
  for (int i = 0; i < 300 && port < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const std::string text = test::read_text(log);
    const std::size_t at = text.find("listening on ws://127.0.0.1:");
    if (at != std::string::npos) port = std::stoi(text.substr(at + 28));
  }
  ASSERT_GT(port, 0) << test::read_text(log);
  {
    PolicyClient client("ws://127.0.0.1:" + std::to_string(port));
    const Request good = test::cloud_request();
    expect_same(client.infer(good).action, in_process(good.cloud, good.robot));
  }
  // `seil eval --server` gives `seil eval --checkpoint`'s per-episode results.
  const std::string out = std::string(SEIL_TEST_TMP) + "/serve_eval";
  std::filesystem::remove_all(out);
  const std::string common = " --episodes 1 --seed 23 --workers 1 --out " + out;
  const test::CommandResult served = test::run_shell(
      std::string(SEIL_BINARY) + " eval --server ws://127.0.0.1:" + std::to_string(port) + common + "/served",
      out + ".log");
  ASSERT_EQ(served.status, 0) << served.err;
  const test::CommandResult local = test::run_shell(
      std::string(SEIL_BINARY) + " eval --checkpoint " + test::random_checkpoint() + common + "/local", out + ".log");
  ASSERT_EQ(local.status, 0) << local.err;
  const auto per_episode = [](const std::string& dir) {
    return nlohmann::json::parse(test::read_text(dir + "/summary.json"))["per_episode"];
  };
  EXPECT_EQ(per_episode(out + "/served"), per_episode(out + "/local"));
  EXPECT_EQ(per_episode(out + "/served").size(), 1u);

  ::kill(pid, SIGTERM);
  EXPECT_EQ(test::wait_exit(pid), 0) << test::read_text(log);
  EXPECT_NE(test::read_text(log).find("stopped after"), std::string::npos) << test::read_text(log);
}

}  // namespace
}  // namespace seil
