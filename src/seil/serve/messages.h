#pragma once
// The policy server's messages, in openpi's convention (docs/robot.md, "Serving"): msgpack maps,
// numpy arrays as maps {__ndarray__: true, data: raw C-order bytes, dtype: "<f4", shape: [...]},
// numpy scalars as {__npgeneric__: true, data, dtype}. Keys may be msgpack strings or byte strings
// (openpi's msgpack_numpy writes the array keys as bytes).
//
// A request is the robot's state (pose, opening, holding) plus either a fused cloud or one depth
// image per calibrated camera; a control message ({__ctrl__: "episode_start", seed}) marks an
// episode's start. Every decoder throws MessageError naming the first bad field.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/depth_image.h"
#include "seil/core/episode.h"
#include "seil/core/error.h"
#include "seil/core/point_cloud.h"

namespace seil::serve {

// A bad message: "field 'F': what is wrong" (or "request: ..." when it is not a map at all).
class MessageError : public Error {
 public:
  using Error::Error;
};

struct DecodeLimits {
  std::size_t max_points = 4'000'000;  // of a cloud
  std::size_t max_cameras = 16;
  std::size_t max_pixels = 4096 * 4096;  // of one depth image
};

struct Request {
  // In the server's input frame (its metadata's `frame`): the world frame W, or the robot's base
  // frame B when the server holds a calibration (it then shifts both into W as `seil import` does).
  RobotState robot;
  PointCloud cloud;                                       // metres; empty when `depth` is given
  std::vector<std::pair<std::string, DepthImage>> depth;  // camera name -> depth in its units
};

struct Control {
  std::string kind;       // "episode_start" or "episode_end"
  bool has_seed = false;  // episode_start: seeds a stochastic policy's sampling
  std::uint64_t seed = 0;
};

struct Message {
  bool is_control = false;
  Request request;
  Control control;
};

// Where a request's time went on the server, in milliseconds.
struct ServerTiming {
  double decode_ms = 0.0;  // msgpack to the request
  double queue_ms = 0.0;   // waiting for the model
  double fusion_ms = 0.0;  // depth images to the fused cloud (0 for a cloud request)
  double policy_ms = 0.0;  // projection and network (PolicyRunner)
  double total_ms = 0.0;   // message received to reply encoded
};

struct Reply {
  Action action;                // metres and radians
  NormalizedAction normalized;  // each component in [-1, 1]
  ServerTiming timing;
};

Message decode_message(const char* data, std::size_t size, const DecodeLimits& limits = {});
std::string encode_request(const Request& request);
std::string encode_control(const Control& control);
std::string encode_reply(const Reply& reply);
// The server's reply to a control message: {__ctrl__: kind, ok: true}.
std::string encode_control_reply(const std::string& kind);
Reply decode_reply(const char* data, std::size_t size);

// The metadata the server sends on connect: a JSON object, as msgpack.
std::string encode_metadata(const nlohmann::json& metadata);
nlohmann::json decode_metadata(const char* data, std::size_t size);

}  // namespace seil::serve
