#include "seil/serve/messages.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <msgpack.hpp>

#include "seil/data/json_file.h"

namespace seil::serve {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  // The field may be a client's key of any length.
  throw MessageError("field '" + data::text_excerpt(field) + "': " + what);
}

const char* type_name(const msgpack::object& o) {
  switch (o.type) {
    case msgpack::type::NIL:
      return "nil";
    case msgpack::type::BOOLEAN:
      return "a boolean";
    case msgpack::type::POSITIVE_INTEGER:
    case msgpack::type::NEGATIVE_INTEGER:
      return "an integer";
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return "a float";
    case msgpack::type::STR:
      return "a string";
    case msgpack::type::BIN:
      return "bytes";
    case msgpack::type::ARRAY:
      return "an array";
    case msgpack::type::MAP:
      return "a map";
    default:
      return "an extension";
  }
}

// Keys are strings or byte strings; anything else is no key of ours.
bool key_of(const msgpack::object& k, std::string* out) {
  if (k.type == msgpack::type::STR) {
    out->assign(k.via.str.ptr, k.via.str.size);
    return true;
  }
  if (k.type == msgpack::type::BIN) {
    out->assign(k.via.bin.ptr, k.via.bin.size);
    return true;
  }
  return false;
}

// A map's entries by key; duplicate and non-string keys are refused.
std::vector<std::pair<std::string, const msgpack::object*>> entries(const msgpack::object& o,
                                                                    const std::string& field) {
  if (o.type != msgpack::type::MAP) fail(field, std::string("expected a map, got ") + type_name(o));
  std::vector<std::pair<std::string, const msgpack::object*>> out;
  for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
    std::string key;
    if (!key_of(o.via.map.ptr[i].key, &key))
      fail(field, std::string("a key is ") + type_name(o.via.map.ptr[i].key) + ", not a string");
    for (const auto& e : out)
      if (e.first == key) fail(field.empty() ? key : field + "/" + key, "given twice");
    out.emplace_back(key, &o.via.map.ptr[i].val);
  }
  return out;
}

std::string join(const std::string& field, const std::string& key) { return field.empty() ? key : field + "/" + key; }

const msgpack::object* find(const std::vector<std::pair<std::string, const msgpack::object*>>& m,
                            const std::string& key) {
  for (const auto& e : m)
    if (e.first == key) return e.second;
  return nullptr;
}

std::string as_string(const msgpack::object& o, const std::string& field) {
  std::string s;
  if (!key_of(o, &s)) fail(field, std::string("expected a string, got ") + type_name(o));
  return s;
}

bool is_marked(const msgpack::object& o, const char* marker) {
  if (o.type != msgpack::type::MAP) return false;
  for (std::uint32_t i = 0; i < o.via.map.size; ++i) {
    std::string key;
    if (key_of(o.via.map.ptr[i].key, &key) && key == marker) return true;
  }
  return false;
}

// A numpy array, still referring to the message's bytes.
struct ArrayView {
  std::string dtype;
  std::vector<std::size_t> shape;
  const char* data = nullptr;
  std::size_t bytes = 0;
};

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

std::size_t item_size(const std::string& dtype) {
  if (dtype == "<f8" || dtype == "<i8" || dtype == "<u8") return 8;
  if (dtype == "<f4" || dtype == "<i4" || dtype == "<u4") return 4;
  if (dtype == "<u2" || dtype == "<i2" || dtype == "<f2") return 2;
  if (dtype == "|u1" || dtype == "|i1" || dtype == "|b1") return 1;
  return 0;
}

ArrayView as_array(const msgpack::object& o, const std::string& field) {
  if (!is_marked(o, "__ndarray__"))
    fail(field, std::string("expected a numpy array ({__ndarray__, data, dtype, shape}), got ") + type_name(o));
  const auto m = entries(o, field);
  ArrayView a;
  bool data = false, dtype = false, shape = false;
  for (const auto& [key, v] : m) {
    const std::string f = join(field, key);
    if (key == "__ndarray__") {
      if (v->type != msgpack::type::BOOLEAN || !v->via.boolean) fail(f, "must be true");
    } else if (key == "data") {
      if (v->type != msgpack::type::BIN) fail(f, std::string("expected bytes, got ") + type_name(*v));
      a.data = v->via.bin.ptr;
      a.bytes = v->via.bin.size;
      data = true;
    } else if (key == "dtype") {
      a.dtype = as_string(*v, f);
      dtype = true;
    } else if (key == "shape") {
      if (v->type != msgpack::type::ARRAY) fail(f, std::string("expected an array, got ") + type_name(*v));
      for (std::uint32_t i = 0; i < v->via.array.size; ++i) {
        const msgpack::object& d = v->via.array.ptr[i];
        if (d.type != msgpack::type::POSITIVE_INTEGER)
          fail(f, "expected non-negative integers, got " + std::string(type_name(d)));
        a.shape.push_back(static_cast<std::size_t>(d.via.u64));
      }
      shape = true;
    } else {
      fail(f, "unknown key of a numpy array");
    }
  }
  if (!data) fail(join(field, "data"), "missing");
  if (!dtype) fail(join(field, "dtype"), "missing");
  if (!shape) fail(join(field, "shape"), "missing");
  const std::size_t item = item_size(a.dtype);
  if (item == 0) fail(join(field, "dtype"), "unknown numpy dtype '" + data::text_excerpt(a.dtype) + "'");
  std::size_t n = 1;
  for (const std::size_t d : a.shape) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d) fail(join(field, "shape"), "too large");
    n *= d;
  }
  if (n > std::numeric_limits<std::size_t>::max() / item || n * item != a.bytes) {
    fail(field, std::to_string(a.bytes) + " bytes of data for shape " + shape_text(a.shape) + " of " + a.dtype);
  }
  return a;
}

double finite(double v, const std::string& field) {
  if (!std::isfinite(v)) fail(field, "not finite (" + std::to_string(v) + ")");
  return v;
}

// A number: a msgpack integer or float, or a numpy scalar of a float or integer dtype.
double as_number(const msgpack::object& o, const std::string& field) {
  switch (o.type) {
    case msgpack::type::POSITIVE_INTEGER:
      return static_cast<double>(o.via.u64);
    case msgpack::type::NEGATIVE_INTEGER:
      return static_cast<double>(o.via.i64);
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return finite(o.via.f64, field);
    default:
      break;
  }
  if (is_marked(o, "__npgeneric__")) {
    const auto m = entries(o, field);
    const msgpack::object* data = find(m, "data");
    if (data == nullptr) fail(join(field, "data"), "missing");
    if (data->type == msgpack::type::BOOLEAN || data->type == msgpack::type::MAP)
      fail(join(field, "data"), std::string("expected a number, got ") + type_name(*data));
    return as_number(*data, join(field, "data"));
  }
  fail(field, std::string("expected a number, got ") + type_name(o));
}

bool as_bool(const msgpack::object& o, const std::string& field) {
  if (o.type == msgpack::type::BOOLEAN) return o.via.boolean;
  if (is_marked(o, "__npgeneric__")) {
    const auto m = entries(o, field);
    const msgpack::object* data = find(m, "data");
    if (data != nullptr && data->type == msgpack::type::BOOLEAN) return data->via.boolean;
    fail(field, "expected a numpy bool");
  }
  fail(field, std::string("expected a boolean, got ") + type_name(o));
}

template <class T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// A float vector or matrix: numpy <f4 / <f8, or (1-d only) a msgpack array of numbers.
std::vector<double> as_floats(const msgpack::object& o, const std::string& field, std::vector<std::size_t>* shape) {
  std::vector<double> out;
  if (o.type == msgpack::type::ARRAY) {
    for (std::uint32_t i = 0; i < o.via.array.size; ++i)
      out.push_back(as_number(o.via.array.ptr[i], field + "/" + std::to_string(i)));
    *shape = {out.size()};
    return out;
  }
  const ArrayView a = as_array(o, field);
  if (a.dtype != "<f4" && a.dtype != "<f8")
    fail(join(field, "dtype"), "expected '<f4' or '<f8', got '" + a.dtype + "'");
  const std::size_t item = a.dtype == "<f4" ? 4 : 8;
  out.resize(a.bytes / item);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = item == 4 ? load<float>(a.data + 4 * i) : load<double>(a.data + 8 * i);
    if (!std::isfinite(out[i])) fail(field, "element " + std::to_string(i) + " is not finite");
  }
  *shape = a.shape;
  return out;
}

Pose as_pose(const msgpack::object& o, const std::string& field) {
  std::vector<std::size_t> shape;
  const std::vector<double> v = as_floats(o, field, &shape);
  if (shape != std::vector<std::size_t>{4}) fail(field, "expected shape (4,) (x, y, z, yaw), got " + shape_text(shape));
  return Pose{v[0], v[1], v[2], v[3]};
}

PointCloud as_cloud(const msgpack::object& o, const std::string& field, const DecodeLimits& limits) {
  if (o.type == msgpack::type::ARRAY) fail(field, "expected a numpy array of shape (N, 3), got an array");
  const ArrayView a = as_array(o, field);
  if (a.dtype != "<f4" && a.dtype != "<f8")
    fail(join(field, "dtype"), "expected '<f4' or '<f8', got '" + a.dtype + "'");
  if (a.shape.size() != 2 || a.shape[1] != 3 || a.shape[0] == 0)
    fail(field, "expected shape (N, 3) with N >= 1, got " + shape_text(a.shape));
  if (a.shape[0] > limits.max_points)
    fail(field, std::to_string(a.shape[0]) + " points, above the limit of " + std::to_string(limits.max_points));
  PointCloud cloud;
  const std::size_t n = a.shape[0];
  cloud.p_W.resize(n);
  const bool f4 = a.dtype == "<f4";
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double v = f4 ? load<float>(a.data + 4 * (3 * i + k)) : load<double>(a.data + 8 * (3 * i + k));
      if (!std::isfinite(v)) fail(field, "point " + std::to_string(i) + " is not finite");
      cloud.p_W[i][k] = static_cast<float>(v);
    }
  }
  cloud.segments.assign(n, kSegmentUnlabelled);
  return cloud;
}

std::vector<std::pair<std::string, DepthImage>> as_depth(const msgpack::object& o, const std::string& field,
                                                         const DecodeLimits& limits) {
  const auto m = entries(o, field);
  if (m.empty()) fail(field, "no camera's image");
  if (m.size() > limits.max_cameras)
    fail(field, std::to_string(m.size()) + " images, above the limit of " + std::to_string(limits.max_cameras));
  std::vector<std::pair<std::string, DepthImage>> out;
  for (const auto& [name, v] : m) {
    const std::string f = join(field, name);
    const ArrayView a = as_array(*v, f);
    if (a.dtype != "<u2") fail(join(f, "dtype"), "expected '<u2' (16-bit depth), got '" + a.dtype + "'");
    if (a.shape.size() != 2 || a.shape[0] == 0 || a.shape[1] == 0)
      fail(f, "expected shape (height, width), got " + shape_text(a.shape));
    if (a.shape[0] * a.shape[1] > limits.max_pixels) fail(f, "image " + shape_text(a.shape) + " too large");
    DepthImage image;
    image.height = static_cast<int>(a.shape[0]);
    image.width = static_cast<int>(a.shape[1]);
    image.units.resize(a.shape[0] * a.shape[1]);
    std::memcpy(image.units.data(), a.data, a.bytes);
    out.emplace_back(name, std::move(image));
  }
  return out;
}

bool reference_bytes(msgpack::type::object_type type, std::size_t, void*) {
  return type == msgpack::type::BIN || type == msgpack::type::STR;  // no copies of images
}

// One complete msgpack value; `what` names the message in errors.
msgpack::object_handle unpack_one(const char* data, std::size_t size, const char* what) {
  // Bounds every count the parser would allocate for, whatever a header claims.
  const msgpack::unpack_limit limit(/*array=*/1 << 16, /*map=*/256, /*str=*/1 << 20,
                                    /*bin=*/std::numeric_limits<std::uint32_t>::max(), /*ext=*/0,
                                    /*depth=*/16);
  std::size_t offset = 0;
  msgpack::object_handle h;
  try {
    h = msgpack::unpack(data, size, offset, reference_bytes, nullptr, limit);
  } catch (const msgpack::insufficient_bytes&) {
    throw MessageError(std::string(what) + ": not msgpack: the message ends inside a value");
  } catch (const msgpack::depth_size_overflow&) {
    throw MessageError(std::string(what) + ": not accepted: nested too deeply");
  } catch (const msgpack::size_overflow& e) {
    throw MessageError(std::string(what) + ": not accepted: " + e.what());
  } catch (const std::exception& e) {
    throw MessageError(std::string(what) + ": not msgpack: " + e.what());
  }
  if (offset != size)
    throw MessageError(std::string(what) + ": not msgpack: " + std::to_string(size - offset) +
                       " bytes after the first value");
  return h;
}

// Packs numpy-style arrays and maps with string keys.
class Writer {
 public:
  Writer() : pk_(buffer_) {}
  void map(std::uint32_t n) { pk_.pack_map(n); }
  void key(const std::string& k) { pk_.pack(k); }
  template <class T>
  void value(const T& v) {
    pk_.pack(v);
  }
  void array(const void* data, std::size_t bytes, const char* dtype, const std::vector<std::size_t>& shape) {
    pk_.pack_map(4);
    pk_.pack(std::string("__ndarray__"));
    pk_.pack(true);
    pk_.pack(std::string("data"));
    pk_.pack_bin(static_cast<std::uint32_t>(bytes));
    pk_.pack_bin_body(static_cast<const char*>(data), static_cast<std::uint32_t>(bytes));
    pk_.pack(std::string("dtype"));
    pk_.pack(std::string(dtype));
    pk_.pack(std::string("shape"));
    pk_.pack_array(static_cast<std::uint32_t>(shape.size()));
    for (const std::size_t d : shape) pk_.pack(static_cast<std::uint64_t>(d));
  }
  std::string str() const { return std::string(buffer_.data(), buffer_.size()); }

 private:
  msgpack::sbuffer buffer_;
  msgpack::packer<msgpack::sbuffer> pk_;
};

}  // namespace

Message decode_message(const char* data, std::size_t size, const DecodeLimits& limits) {
  const msgpack::object_handle h = unpack_one(data, size, "request");
  const msgpack::object& root = h.get();
  if (root.type != msgpack::type::MAP)
    throw MessageError(std::string("request: expected a map, got ") + type_name(root));
  const auto m = entries(root, "");
  Message out;
  if (const msgpack::object* ctrl = find(m, "__ctrl__")) {
    out.is_control = true;
    out.control.kind = as_string(*ctrl, "__ctrl__");
    if (out.control.kind != "episode_start" && out.control.kind != "episode_end")
      fail("__ctrl__", "expected 'episode_start' or 'episode_end', got '" + data::text_excerpt(out.control.kind) + "'");
    for (const auto& [key, v] : m) {
      if (key == "__ctrl__") continue;
      if (key != "seed" || out.control.kind != "episode_start") fail(key, "unknown key of a control message");
      if (v->type != msgpack::type::POSITIVE_INTEGER)
        fail(key, std::string("expected a non-negative integer, got ") + type_name(*v));
      out.control.has_seed = true;
      out.control.seed = v->via.u64;
    }
    return out;
  }
  bool pose = false, opening = false, holding = false;
  bool cloud = false, depth = false;
  for (const auto& [key, v] : m) {
    if (key == "pose") {
      out.request.robot.pose = as_pose(*v, key);
      pose = true;
    } else if (key == "opening") {
      const double o = as_number(*v, key);
      if (o < 0.0 || o > 1.0) fail(key, "expected an open ratio in [0, 1], got " + std::to_string(o));
      out.request.robot.opening = o;
      opening = true;
    } else if (key == "holding") {
      out.request.robot.holding = as_bool(*v, key);
      holding = true;
    } else if (key == "cloud") {
      out.request.cloud = as_cloud(*v, key, limits);
      cloud = true;
    } else if (key == "depth") {
      out.request.depth = as_depth(*v, key, limits);
      depth = true;
    } else {
      fail(key, "unknown key (a request has pose, opening, holding and one of cloud or depth)");
    }
  }
  if (!pose) fail("pose", "missing");
  if (!opening) fail("opening", "missing");
  if (!holding) fail("holding", "missing");
  if (cloud == depth)
    fail(cloud ? "depth" : "cloud", cloud ? "given with 'cloud': send one of them" : "missing (or 'depth')");
  return out;
}

std::string encode_request(const Request& r) {
  Writer w;
  w.map(4);
  w.key("pose");
  const double pose[4] = {r.robot.pose.x, r.robot.pose.y, r.robot.pose.z, r.robot.pose.yaw};
  w.array(pose, sizeof(pose), "<f8", {4});
  w.key("opening");
  w.value(r.robot.opening);
  w.key("holding");
  w.value(r.robot.holding);
  if (r.depth.empty()) {
    w.key("cloud");
    w.array(r.cloud.p_W.data(), r.cloud.size() * 3 * sizeof(float), "<f4", {r.cloud.size(), 3});
  } else {
    w.key("depth");
    w.map(static_cast<std::uint32_t>(r.depth.size()));
    for (const auto& [name, image] : r.depth) {
      w.key(name);
      w.array(image.units.data(), image.units.size() * 2, "<u2",
              {static_cast<std::size_t>(image.height), static_cast<std::size_t>(image.width)});
    }
  }
  return w.str();
}

std::string encode_control(const Control& c) {
  Writer w;
  w.map(c.has_seed ? 2 : 1);
  w.key("__ctrl__");
  w.value(c.kind);
  if (c.has_seed) {
    w.key("seed");
    w.value(c.seed);
  }
  return w.str();
}

std::string encode_control_reply(const std::string& kind) {
  Writer w;
  w.map(2);
  w.key("__ctrl__");
  w.value(kind);
  w.key("ok");
  w.value(true);
  return w.str();
}

std::string encode_reply(const Reply& r) {
  Writer w;
  w.map(3);
  w.key("action");
  const double a[5] = {r.action.p_open, r.action.dx, r.action.dy, r.action.dz, r.action.dyaw};
  w.array(a, sizeof(a), "<f8", {5});
  w.key("action_normalized");
  w.array(r.normalized.data(), sizeof(float) * 5, "<f4", {5});
  w.key("server_timing");
  w.map(5);
  w.key("decode_ms");
  w.value(r.timing.decode_ms);
  w.key("queue_ms");
  w.value(r.timing.queue_ms);
  w.key("fusion_ms");
  w.value(r.timing.fusion_ms);
  w.key("policy_ms");
  w.value(r.timing.policy_ms);
  w.key("total_ms");
  w.value(r.timing.total_ms);
  return w.str();
}

Reply decode_reply(const char* data, std::size_t size) {
  const msgpack::object_handle h = unpack_one(data, size, "reply");
  const auto m = entries(h.get(), "");
  Reply r;
  const msgpack::object* action = find(m, "action");
  const msgpack::object* normalized = find(m, "action_normalized");
  const msgpack::object* timing = find(m, "server_timing");
  if (action == nullptr) fail("action", "missing");
  if (normalized == nullptr) fail("action_normalized", "missing");
  std::vector<std::size_t> shape;
  const std::vector<double> a = as_floats(*action, "action", &shape);
  if (shape != std::vector<std::size_t>{5}) fail("action", "expected shape (5,), got " + shape_text(shape));
  r.action = Action{a[0], a[1], a[2], a[3], a[4]};
  const std::vector<double> u = as_floats(*normalized, "action_normalized", &shape);
  if (shape != std::vector<std::size_t>{5}) fail("action_normalized", "expected shape (5,), got " + shape_text(shape));
  for (int i = 0; i < 5; ++i) r.normalized[i] = static_cast<float>(u[i]);
  if (timing != nullptr) {
    for (const auto& [key, v] : entries(*timing, "server_timing")) {
      const double ms = as_number(*v, "server_timing/" + key);
      if (key == "decode_ms") r.timing.decode_ms = ms;
      if (key == "queue_ms") r.timing.queue_ms = ms;
      if (key == "fusion_ms") r.timing.fusion_ms = ms;
      if (key == "policy_ms") r.timing.policy_ms = ms;
      if (key == "total_ms") r.timing.total_ms = ms;
    }
  }
  return r;
}

std::string encode_metadata(const nlohmann::json& metadata) {
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_msgpack(metadata);
  return std::string(bytes.begin(), bytes.end());
}

nlohmann::json decode_metadata(const char* data, std::size_t size) {
  try {
    return nlohmann::json::from_msgpack(data, data + size);
  } catch (const nlohmann::json::exception& e) {
    throw MessageError(std::string("metadata: not msgpack: ") + e.what());
  }
}

}  // namespace seil::serve
