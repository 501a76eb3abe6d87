#pragma once
// What the policy server's tests share: a randomly initialised policy saved as a checkpoint, a
// cloud to ask about, and a bare TCP socket that speaks just enough HTTP and websocket framing to
// misbehave as a faulty client would.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <msgpack.hpp>
#include <string>
#include <utility>
#include <vector>

#include "seil/nn/policy.h"
#include "seil/serve/messages.h"
#include "seil/sim/config_json.h"
#include "seil/train/checkpoint.h"
#include "seil/train/train_config.h"

namespace seil::test {

// A tiny CNN BC policy (32 x 32 input), random weights, seeded: written once per process.
inline const std::string& random_checkpoint() {
  static const std::string path = [] {
    const std::string dir = std::string(SEIL_TEST_TMP) + "/serve_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    train::TrainConfig c = train::make_train_config("cnn_bc", "cpu");
    c.policy.input_size = 32;
    c.policy.first_pool = false;
    c.buffer.observation.size_px = 32;
    torch::manual_seed(5);
    auto policy = nn::make_policy(c.policy);
    train::CheckpointMeta meta;
    meta.config = c;
    meta.task = "block_stacking";
    sim::SimulationConfig sim;
    sim.rig = sim::CameraRigConfig::reference(64);  // small cameras: quick closed-loop episodes
    meta.simulation = sim::simulation_config_json(sim);
    train::save_checkpoint(dir + "/random.ckpt", meta, *policy, nullptr);
    return dir + "/random.ckpt";
  }();
  return path;
}

// A table top with one block, points every 5 mm, world frame.
inline PointCloud table_cloud(double block_y = 0.05) {
  PointCloud cloud;
  for (int i = 0; i <= 80; ++i) {
    for (int j = 0; j <= 80; ++j) {
      const double x = 0.25 + i * 0.005, y = -0.2 + j * 0.005;
      const double z = std::abs(x - 0.45) <= 0.02 && std::abs(y - block_y) <= 0.02 ? 0.04 : 0.0;
      cloud.push_back(Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                      kSegmentUnlabelled);
    }
  }
  return cloud;
}

inline serve::Request cloud_request(double block_y = 0.05) {
  serve::Request r;
  r.robot = RobotState{Pose{0.45, 0.0, 0.1, 0.0}, 1.0, false};
  r.cloud = table_cloud(block_y);
  return r;
}

// Requests packed by hand, field by field, to break one at a time.
using Packer = msgpack::packer<msgpack::sbuffer>;
using FieldWriter = std::function<void(Packer&)>;

inline void pack_ndarray(Packer& p, const void* data, std::size_t bytes, const std::string& dtype,
                         const std::vector<std::size_t>& shape) {
  p.pack_map(4);
  p.pack(std::string("__ndarray__"));
  p.pack(true);
  p.pack(std::string("data"));
  p.pack_bin(static_cast<std::uint32_t>(bytes));
  p.pack_bin_body(static_cast<const char*>(data), static_cast<std::uint32_t>(bytes));
  p.pack(std::string("dtype"));
  p.pack(dtype);
  p.pack(std::string("shape"));
  p.pack(shape);
}

inline std::vector<std::pair<std::string, FieldWriter>> request_fields(const serve::Request& r) {
  return {{"pose",
           [r](Packer& p) {
             const double pose[4] = {r.robot.pose.x, r.robot.pose.y, r.robot.pose.z, r.robot.pose.yaw};
             pack_ndarray(p, pose, sizeof(pose), "<f8", {4});
           }},
          {"opening", [r](Packer& p) { p.pack(r.robot.opening); }},
          {"holding", [r](Packer& p) { p.pack(r.robot.holding); }},
          {"cloud", [r](Packer& p) {
             pack_ndarray(p, r.cloud.p_W.data(), r.cloud.size() * 12, "<f4", {r.cloud.size(), 3});
           }}};
}

inline std::string pack_fields(const std::vector<std::pair<std::string, FieldWriter>>& fields) {
  msgpack::sbuffer buffer;
  Packer p(buffer);
  p.pack_map(static_cast<std::uint32_t>(fields.size()));
  for (const auto& [key, write] : fields) {
    p.pack(key);
    write(p);
  }
  return std::string(buffer.data(), buffer.size());
}

// A TCP connection to 127.0.0.1:port; -1 when refused.
inline int connect_tcp(int port, int receive_buffer = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (receive_buffer > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof(receive_buffer));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

inline bool send_all(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Reads until the end of the HTTP head (or of the connection).
inline std::string read_http_head(int fd) {
  std::string head;
  char c;
  while (head.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) head += c;
  return head;
}

inline std::string http_get(int port, const std::string& path) {
  const int fd = connect_tcp(port);
  send_all(fd, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  std::string all;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof(buffer), 0)) > 0;) all.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  return all;
}

// A websocket connection by hand: the upgrade, then frames written directly.
inline int raw_websocket(int port, int receive_buffer = 0) {
  const int fd = connect_tcp(port, receive_buffer);
  send_all(fd,
           "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
  read_http_head(fd);
  return fd;
}

// The header of a masked client frame (a zero mask: the payload goes as it is) announcing
// `length` payload bytes.
inline std::string frame_header(std::uint64_t length, int opcode = 2) {
  std::string h(1, static_cast<char>(0x80 | opcode));
  if (length < 126) {
    h += static_cast<char>(0x80 | length);
  } else if (length < 65536) {
    h += static_cast<char>(0x80 | 126);
    h += static_cast<char>(length >> 8);
    h += static_cast<char>(length & 0xff);
  } else {
    h += static_cast<char>(0x80 | 127);
    for (int i = 7; i >= 0; --i) h += static_cast<char>((length >> (8 * i)) & 0xff);
  }
  return h + std::string(4, '\0');
}

inline std::string frame(const std::string& payload, int opcode = 2) {
  return frame_header(payload.size(), opcode) + payload;
}

}  // namespace seil::test
