#include "seil/train/train_config.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "seil/core/error.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"

namespace seil {
namespace {

// Every field once, by its JSON path: to_json and from_json both walk this list.
template <typename Visit>
void visit_fields(TrainConfig& c, Visit&& v) {
  v("/method", c.method);
  v("/protocol", c.protocol);
  v("/steps", c.steps);
  v("/batch_size", c.batch_size);
  v("/lr", c.lr);
  v("/weight_decay", c.weight_decay);
  v("/lr_step_every", c.lr_step_every);
  v("/lr_gamma", c.lr_gamma);
  v("/lr_warmup", c.lr_warmup);
  v("/eval_every", c.eval_every);
  v("/eval_episodes", c.eval_episodes);
  v("/seed", c.seed);
  v("/eval_seed", c.eval_seed);
  v("/threads", c.threads);
  v("/device", c.device);
  v("/precision", c.precision);
  v("/log_every", c.log_every);
  nn::PolicyConfig& p = c.policy;
  v("/policy/architecture", p.architecture);
  v("/policy/input_size", p.input_size);
  v("/policy/n_hidden", p.n_hidden);
  v("/policy/dihedral", p.dihedral);
  v("/policy/first_pool", p.first_pool);
  v("/policy/field_norm", p.field_norm);
  v("/policy/output", p.output);
  v("/policy/ibc_negatives", p.ibc_negatives);
  v("/policy/ibc_samples", p.ibc_samples);
  v("/policy/ibc_iterations", p.ibc_iterations);
  v("/policy/ibc_noise", p.ibc_noise);
  v("/policy/ibc_bound", p.ibc_bound);
  BufferConfig& b = c.buffer;
  v("/buffer/seed", b.seed);
  v("/buffer/observation/size_px", b.observation.size_px);
  v("/buffer/observation/extent_m", b.observation.extent_m);
  v("/buffer/observation/rotate_with_yaw", b.observation.rotate_with_yaw);
  v("/buffer/observation/crop_above_tip_m", b.observation.crop_above_tip_m);
  v("/buffer/observation/crop_min_m", b.observation.crop_min_m);
  v("/buffer/observation/draw_fingers", b.observation.draw_fingers);
  v("/buffer/fusion/drop_gripper", b.fusion.drop_gripper);
  v("/buffer/fusion/max_height_m", b.fusion.max_height_m);
  v("/buffer/transition_simulation", b.transition_simulation);
  v("/buffer/ts/breadth_n", b.ts.breadth_n);
  v("/buffer/ts/depth_m", b.ts.depth_m);
  v("/buffer/ts/sigma", b.ts.sigma);
  v("/buffer/ts/validity_check", b.ts.validity_check);
  v("/buffer/ts/data_balancing", b.ts.data_balancing);
  v("/buffer/ts/reference_trigger", b.ts.reference_trigger);
  v("/buffer/ts/reference_min_z_m", b.ts.reference_min_z_m);
  v("/buffer/rotation/enabled", b.rotation.enabled);
  v("/buffer/rotation/angles_per_sample", b.rotation.angles_per_sample);
  v("/buffer/rotation/include_identity", b.rotation.include_identity);
  v("/buffer/rotation/reproject", b.rotation.reproject);
}

const char* rule_name(OutOfBoxRule r) { return r == OutOfBoxRule::kClip ? "clip" : "scale"; }

bool is_one_of(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"seil", "equi_bc", "cnn_bc", "cnn_bc_ts", "implicit_bc"};
  return names;
}

const std::vector<std::string>& protocol_names() {
  static const std::vector<std::string> names = {"cpu", "paper"};
  return names;
}

std::string name_list(const std::vector<std::string>& names, const std::string& last_separator) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == names.size() ? last_separator : ", ") + names[i];
  }
  return list;
}

void apply_method(const std::string& method, TrainConfig* c) {
  if (!is_one_of(method_names(), method)) {
    throw Error("unknown method '" + method + "' (known: " + name_list(method_names()) + ")");
  }
  c->method = method;
  c->buffer.transition_simulation = method == "seil" || method == "cnn_bc_ts";
  c->policy.architecture = method == "seil" || method == "equi_bc" ? "equivariant"
                           : method == "implicit_bc"               ? "implicit"
                                                                   : "cnn";
  // Without it some seeds never learn the planar move (docs/method.md, "Why some seeds did not
  // learn"); "policy": {"field_norm": false} in a --config restores the reference's network.
  c->policy.field_norm = c->policy.architecture == "equivariant";
  if (method == "implicit_bc") {
    c->weight_decay = 0.0;  // the reference's IBC optimiser
    c->lr_step_every = 100;
    c->lr_gamma = 0.99;
  }
}

void apply_protocol(const std::string& protocol, TrainConfig* c) {
  c->protocol = protocol;
  if (protocol == "paper") {
    // The reference's numbers (reference-implementation.md section 1).
    c->steps = 20000;
    c->batch_size = 128;
    c->precision = "fp32";
    c->eval_every = 2000;
    c->eval_episodes = 50;
    c->policy.input_size = 128;
    c->policy.n_hidden = 64;
    c->policy.first_pool = true;
    c->policy.ibc_negatives = 2048;
    c->policy.ibc_samples = 2048;
    c->buffer.observation.size_px = 128;
    return;
  }
  if (protocol == "cpu") {
    // Chosen by measurement on the 2-core machine (docs/results.md).
    c->steps = 3000;
    c->batch_size = 64;
    c->eval_every = 500;
    c->eval_episodes = 20;
    c->precision = "bf16";
    // Not the reference's tanh: on the +-1 labels tanh saturates and some runs never recover
    // (the head-output grid and the collapse probe, docs/results.md).
    c->policy.output = "linear";
    c->policy.input_size = 64;
    c->policy.n_hidden = 16;
    c->policy.first_pool = false;
    c->policy.ibc_negatives = 256;
    c->policy.ibc_samples = 1024;
    c->buffer.observation.size_px = 64;
    return;
  }
  throw Error("unknown protocol '" + protocol + "' (known: " + name_list(protocol_names()) + ")");
}

TrainConfig make_train_config(const std::string& method, const std::string& protocol) {
  // Method first, as check_train_config reports them; the two set disjoint fields.
  TrainConfig c;
  apply_method(method, &c);
  apply_protocol(protocol, &c);
  return c;
}

nlohmann::json to_json(const TrainConfig& config) {
  TrainConfig c = config;
  nlohmann::json j;
  visit_fields(c, [&j](const char* path, auto& value) { j[nlohmann::json::json_pointer(path)] = value; });
  j["buffer"]["rotation"]["out_of_box"] = rule_name(c.buffer.rotation.out_of_box);
  return j;
}

namespace {

// Leaf paths of a JSON object ("/a/b"), to reject keys no field reads (a typo must not be
// silently ignored).
void leaf_paths(const nlohmann::json& j, const std::string& prefix, std::vector<std::string>* out) {
  if (!j.is_object()) {
    out->push_back(prefix);
    return;
  }
  for (auto it = j.begin(); it != j.end(); ++it) leaf_paths(it.value(), prefix + "/" + it.key(), out);
}

}  // namespace

std::string config_mismatch(const TrainConfig& saved, const TrainConfig& now) {
  nlohmann::json a = to_json(saved), b = to_json(now);
  for (auto* j : {&a, &b}) {
    j->erase("steps");
    j->erase("log_every");
    j->erase("threads");
    j->erase("device");
  }
  if (a == b) return "";
  const nlohmann::json diff = nlohmann::json::diff(a, b);
  return diff.empty() ? "" : diff[0].value("path", std::string("?"));
}

TrainConfig train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": a training config must be a JSON object");
  TrainConfig c = base;
  std::vector<std::string> known = {"/buffer/rotation/out_of_box"};
  visit_fields(c, [&known](const char* path, auto&) { known.emplace_back(path); });
  std::vector<std::string> present;
  leaf_paths(j, "", &present);
  for (const std::string& path : present) {
    if (std::find(known.begin(), known.end(), path) == known.end()) {
      throw Error(source + ": field '" + path.substr(1) + "' is not a training setting");
    }
  }
  visit_fields(c, [&j, &source](const char* path, auto& value) {
    const nlohmann::json::json_pointer ptr(path);
    if (!j.contains(ptr)) return;
    try {
      value = j.at(ptr).get<std::decay_t<decltype(value)>>();
    } catch (const nlohmann::json::exception&) {
      throw Error(source + ": field '" + std::string(path + 1) + "': wrong type, got " + j.at(ptr).dump());
    }
  });
  const nlohmann::json::json_pointer rule("/buffer/rotation/out_of_box");
  if (j.contains(rule)) {
    const std::string r = j.at(rule).is_string() ? j.at(rule).get<std::string>() : j.at(rule).dump();
    if (r != "scale" && r != "clip") {
      throw Error(source + ": field 'buffer/rotation/out_of_box': expected \"scale\" or \"clip\", got " + r);
    }
    c.buffer.rotation.out_of_box = r == "clip" ? OutOfBoxRule::kClip : OutOfBoxRule::kScale;
  }
  check_train_config(c, source);
  return c;
}

void check_train_config(const TrainConfig& c, const std::string& source) {
  auto fail = [&source](const std::string& field, const std::string& rule, const std::string& got) {
    throw Error(source + ": field '" + field + "': " + rule + ", got " + got);
  };
  auto at_least = [&fail](const std::string& field, long long value, long long min) {
    if (value < min) fail(field, "must be at least " + std::to_string(min), std::to_string(value));
  };
  auto positive = [&fail](const std::string& field, double value) {
    if (!(value > 0) || !std::isfinite(value)) fail(field, "must be a positive number", std::to_string(value));
  };
  auto non_negative = [&fail](const std::string& field, double value) {
    if (!(value >= 0) || !std::isfinite(value)) fail(field, "must be a non-negative number", std::to_string(value));
  };
  if (!is_one_of(method_names(), c.method)) {
    fail("method", "expected one of " + name_list(method_names()), "'" + c.method + "'");
  }
  if (!is_one_of(protocol_names(), c.protocol)) {
    fail("protocol", "expected one of " + name_list(protocol_names()), "'" + c.protocol + "'");
  }
  at_least("steps", c.steps, 1);
  at_least("batch_size", c.batch_size, 1);
  positive("lr", c.lr);
  non_negative("weight_decay", c.weight_decay);
  at_least("lr_step_every", c.lr_step_every, 0);
  positive("lr_gamma", c.lr_gamma);
  at_least("lr_warmup", c.lr_warmup, 0);
  at_least("eval_every", c.eval_every, 1);
  at_least("eval_episodes", c.eval_episodes, 0);
  at_least("threads", c.threads, 1);
  at_least("log_every", c.log_every, 1);
  try {
    nn::check_device_name(c.device);
  } catch (const Error& e) {
    throw Error(source + ": field 'device': " + e.what());
  }
  try {
    nn::check_precision(c.precision);
  } catch (const Error& e) {
    throw Error(source + ": field 'precision': " + e.what());
  }
  try {
    nn::check_policy_config(c.policy);
  } catch (const std::invalid_argument& e) {
    throw Error(source + ": " + e.what());
  }
  at_least("buffer/observation/size_px", c.buffer.observation.size_px, 8);
  if (c.policy.architecture == "equivariant" && c.policy.input_size != c.buffer.observation.size_px) {
    fail("policy/input_size", "the equivariant network takes the observation's size (buffer/observation/size_px " +
                                  std::to_string(c.buffer.observation.size_px) + ")",
         std::to_string(c.policy.input_size));
  }
  positive("buffer/observation/extent_m", c.buffer.observation.extent_m);
  at_least("buffer/ts/breadth_n", c.buffer.ts.breadth_n, 0);
  at_least("buffer/ts/depth_m", c.buffer.ts.depth_m, 0);
  non_negative("buffer/ts/sigma", c.buffer.ts.sigma);
  at_least("buffer/rotation/angles_per_sample", c.buffer.rotation.angles_per_sample, 1);
}

TrainConfig saved_train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source) {
  // Each field added since the first saved configs, with what the program did before it.
  static const std::vector<std::pair<std::string, nlohmann::json>> kBefore = {
      {"/policy/output", "tanh"},
      {"/lr_warmup", 0},
      {"/policy/field_norm", false},
  };
  nlohmann::json full = j;
  for (const auto& [path, value] : kBefore) {
    const nlohmann::json::json_pointer ptr(path);
    if (full.is_object() && !full.contains(ptr)) full[ptr] = value;
  }
  return train_config_from_json(full, base, source);
}

double learning_rate_at(const TrainConfig& config, int step) {
  double lr = config.lr;
  if (config.lr_warmup > 0 && step < config.lr_warmup) lr *= (step + 1.0) / config.lr_warmup;
  if (config.lr_step_every > 0) lr *= std::pow(config.lr_gamma, step / config.lr_step_every);
  return lr;
}

}  // namespace seil
