#include "seil/train/train_config.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include "seil/core/error.h"
#include "seil/data/json_fields.h"
#include "seil/data/json_file.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"

namespace seil::train {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// What a setting does and, for a number, the interval it must lie in.
struct Setting {
  const char* what;
  double lo = -kInf, hi = kInf;
  bool lo_open = false;                      // lo itself is outside
  Setting(const char* what) : what(what) {}  // NOLINT: a bare text means no range
  Setting(const char* what, double lo, double hi = kInf, bool lo_open = false)
      : what(what), lo(lo), hi(hi), lo_open(lo_open) {}
  bool has_range() const { return lo != -kInf || hi != kInf; }
};

using data::json_fields::number_text;

// "must be at least 1", "must be a positive number", ...: how a setting's range reads.
std::string range_text(const Setting& s, bool integral) {
  if (s.hi != kInf && integral) return "must be from " + number_text(s.lo) + " to " + number_text(s.hi);
  if (s.hi != kInf) return "must be in [" + number_text(s.lo) + ", " + number_text(s.hi) + "]";
  if (integral) return "must be at least " + number_text(s.lo_open ? s.lo + 1 : s.lo);
  if (s.lo == 0) return s.lo_open ? "must be a positive number" : "must be a non-negative number";
  return std::string("must be ") + (s.lo_open ? "above " : "at least ") + number_text(s.lo);
}

// Every field once, by its JSON path, with what it does and its range: to_json, from_json,
// check_train_config and docs/config.md (settings_reference_markdown) all walk this list.
template <typename Visit>
void visit_fields(TrainConfig& c, Visit&& v) {
  nn::PolicyConfig& p = c.policy;
  data::BufferConfig& b = c.buffer;
  v("/method", c.method, Setting{"the method: its policy, TS and own settings (the table below)"});
  v("/protocol", c.protocol, Setting{"the protocol: sizes, steps and evaluations (apply_protocol)"});
  v("/steps", c.steps, Setting{"gradient steps", 1});
  v("/batch_size", c.batch_size, Setting{"samples per step", 1, 65536});
  v("/gradient_shards", c.gradient_shards,
    Setting{"the batch's gradient summed from this many shards, one after another (at least --nproc's)", 1, 65536});
  v("/lr", c.lr, Setting{"Adam learning rate", 0, kInf, true});
  v("/weight_decay", c.weight_decay, Setting{"Adam's L2 weight decay", 0});
  v("/lr_step_every", c.lr_step_every, Setting{"StepLR period in steps (0: a constant rate)", 0});
  v("/lr_gamma", c.lr_gamma, Setting{"StepLR's factor per period", 0, kInf, true});
  v("/lr_warmup", c.lr_warmup, Setting{"steps of linear warm-up from lr / lr_warmup to lr (0: none)", 0});
  v("/eval_every", c.eval_every, Setting{"steps between closed-loop evaluations", 1});
  v("/eval_episodes", c.eval_episodes, Setting{"episodes per evaluation (0: none)", 0});
  v("/norm_statistics_batches", c.norm_statistics_batches,
    Setting{"field norms: running statistics recomputed from this many batches before each evaluation (0: momentum)",
            0});
  v("/seed", c.seed, Setting{"seed of the network, the buffer and the batches (64-bit)"});
  v("/eval_seed", c.eval_seed, Setting{"seed of the evaluations' initial states, never a demonstration's (64-bit)"});
  v("/threads", c.threads, Setting{"CPU threads of the training steps and evaluation workers", 1, 1024});
  v("/device", c.device, Setting{"cpu, cuda or cuda:N"});
  v("/precision", c.precision, Setting{"the convolutions' number format (docs/method.md, \"Precision\")"});
  v("/log_every", c.log_every, Setting{"steps between progress lines", 1});
  v("/policy/architecture", p.architecture, Setting{"the policy network"});
  v("/policy/input_size", p.input_size,
    Setting{"the network's input side in pixels (the observation's, for the equivariant one)", 8, 1024});
  v("/policy/n_hidden", p.n_hidden, Setting{"width: the equivariant network's fields, the CNNs' channels", 1, 1024});
  v("/policy/dihedral", p.dihedral, Setting{"equivariant: D4 (true) or C4 (false)"});
  v("/policy/first_pool", p.first_pool, Setting{"equivariant: the first max-pool (off for 64 x 64 inputs)"});
  v("/policy/field_norm", p.field_norm, Setting{"equivariant: a batch norm of every stage's fields before its ReLU"});
  v("/policy/output", p.output, Setting{"how the head's output becomes the action (tanh: the reference's)"});
  v("/policy/ibc_negatives", p.ibc_negatives, Setting{"implicit: counter-examples per sample for InfoNCE", 1, 65536});
  v("/policy/ibc_samples", p.ibc_samples, Setting{"implicit: the derivative-free optimiser's population", 1, 65536});
  v("/policy/ibc_iterations", p.ibc_iterations, Setting{"implicit: the optimiser's iterations", 1, 1000});
  v("/policy/ibc_noise", p.ibc_noise, Setting{"implicit: resampling noise, halved every iteration", 0});
  v("/policy/ibc_bound", p.ibc_bound, Setting{"implicit: samples live in [-bound, bound]^5", 0, kInf, true});
  v("/buffer/seed", b.seed, Setting{"seed of Transition Simulation and the rotation angles (64-bit)"});
  v("/buffer/observation/size_px", b.observation.size_px, Setting{"the observation image's side in pixels", 8, 1024});
  v("/buffer/observation/extent_m", b.observation.extent_m, Setting{"the observation's side in metres", 0, kInf, true});
  v("/buffer/observation/rotate_with_yaw", b.observation.rotate_with_yaw,
    Setting{"image axes follow the gripper's yaw (the reference: false)"});
  v("/buffer/observation/crop_above_tip_m", b.observation.crop_above_tip_m,
    Setting{"drop points higher than this above the gripper's tip"});
  v("/buffer/observation/crop_min_m", b.observation.crop_min_m, Setting{"but keep every point below this height", 0});
  v("/buffer/observation/draw_fingers", b.observation.draw_fingers,
    Setting{"draw the fingers into the image at depth 0"});
  v("/buffer/fusion/drop_gripper", b.fusion.drop_gripper, Setting{"remove the robot's own points from the cloud"});
  v("/buffer/fusion/max_height_m", b.fusion.max_height_m, Setting{"drop points above this height", 0, kInf, true});
  v("/buffer/transition_simulation", b.transition_simulation, Setting{"Transition Simulation on (seil, cnn_bc_ts)"});
  v("/buffer/ts/breadth_n", b.ts.breadth_n, Setting{"TS: simulated transitions per expert step (n)", 0, 1000});
  v("/buffer/ts/depth_m", b.ts.depth_m, Setting{"TS: chained steps per simulated transition (m)", 0, 1000});
  v("/buffer/ts/sigma", b.ts.sigma, Setting{"TS: noise std in normalised action units", 0});
  v("/buffer/ts/validity_check", b.ts.validity_check,
    Setting{"TS: the paper's check (in the workspace, fingers free, not holding)"});
  v("/buffer/ts/data_balancing", b.ts.data_balancing,
    Setting{"TS: an invalid sample becomes a copy of the expert pair"});
  v("/buffer/ts/holding", b.ts.holding,
    Setting{"TS: simulate steps with an object in hand, carrying its points with the gripper"});
  v("/buffer/ts/min_motion", b.ts.min_motion,
    Setting{"TS: a step moving less than this on every pose axis (normalised), the gripper unchanged, is a pause, "
            "not simulated (0: none)",
            0});
  v("/buffer/ts/reference_trigger", b.ts.reference_trigger, Setting{"TS: simulate only where the reference code does"});
  v("/buffer/ts/reference_min_z_m", b.ts.reference_min_z_m,
    Setting{"TS: the reference's z clip, without the validity check"});
  v("/buffer/rotation/enabled", b.rotation.enabled, Setting{"the SO(2) rotation augmentation"});
  v("/buffer/rotation/angles_per_sample", b.rotation.angles_per_sample,
    Setting{"K: angles drawn once per sample, one chosen per batch", 1, 1024});
  v("/buffer/rotation/include_identity", b.rotation.include_identity,
    Setting{"the unrotated sample is one more choice"});
  v("/buffer/rotation/reproject", b.rotation.reproject,
    Setting{"rotate the cloud and re-project, instead of resampling the image"});
  v("/buffer/rotation/out_of_box", b.rotation.out_of_box,
    Setting{"a rotated (dx, dy) outside the unit box: scaled back into it, or clipped"});
}

bool is_one_of(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

const std::vector<std::string>& protocol_names() {
  static const std::vector<std::string> names = {"cpu", "paper"};
  return names;
}

void apply_method(const std::string& method, TrainConfig* c) {
  const Method& m = method_named(method);
  c->method = m.name;
  c->buffer.transition_simulation = m.transition_simulation;
  c->policy.architecture = m.policy;
  // Without it some seeds never learn the planar move (docs/method.md, "Why some seeds did not
  // learn"); "policy": {"field_norm": false} in a --config restores the reference's network.
  c->policy.field_norm = m.policy == nn::Architecture::kEquivariant;
  if (m.defaults) m.defaults(c);
}

void apply_protocol(const std::string& protocol, TrainConfig* c) {
  c->protocol = protocol;
  if (protocol == "paper") {
    // The reference code's numbers (docs/method.md, "The two protocols").
    c->steps = 20000;
    c->batch_size = 128;
    c->precision = nn::Precision::kFp32;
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
    c->precision = nn::Precision::kBf16;
    // Not the reference's tanh: on the +-1 labels tanh saturates and some runs never recover
    // (the head-output grid and the collapse probe, docs/results.md).
    c->policy.output = nn::HeadOutput::kLinear;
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
  visit_fields(c, [&j](const char* path, auto& value, const Setting&) {
    j[nlohmann::json::json_pointer(path)] = data::json_fields::write_value(value);
  });
  return j;
}

namespace {

// Every non-object value below j with its JSON pointer ("/buffer/ts/sigma"), to reject keys
// no field reads (a typo must not be silently ignored). A key holding '/' is escaped as JSON
// pointers do ("~1"), so {"buffer/ts/sigma": 1} is no setting's path.
void leaf_paths(const nlohmann::json& j, const std::string& prefix,
                std::vector<std::pair<std::string, const nlohmann::json*>>* out) {
  if (!j.is_object()) {
    out->emplace_back(prefix, &j);
    return;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string key;
    for (const char c : it.key()) key += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    leaf_paths(it.value(), prefix + "/" + key, out);
  }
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
  // Transition Simulation's settings do nothing in a run without it (a CNN BC run written
  // before a TS setting existed is the same run).
  if (!saved.buffer.transition_simulation && !now.buffer.transition_simulation) {
    a["buffer"].erase("ts");
    b["buffer"].erase("ts");
  }
  if (a == b) return "";
  const nlohmann::json diff = nlohmann::json::diff(a, b);
  return diff.empty() ? "" : diff[0].value("path", std::string("?"));
}

TrainConfig train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": a training config must be a JSON object");
  TrainConfig c = base;
  std::vector<std::string> known;
  visit_fields(c, [&known](const char* path, auto&, const Setting&) { known.emplace_back(path); });
  std::vector<std::pair<std::string, const nlohmann::json*>> present;
  leaf_paths(j, "", &present);
  for (const auto& [path, value] : present) {
    if (std::find(known.begin(), known.end(), path) != known.end()) continue;
    const bool group = std::any_of(known.begin(), known.end(),
                                   [&path = path](const std::string& k) { return k.rfind(path + "/", 0) == 0; });
    if (group) {
      throw Error(source + ": field '" + data::text_excerpt(path.substr(1)) +
                  "': expected an object of settings, got " + data::json_excerpt(*value));
    }
    throw Error(source + ": field '" + data::text_excerpt(path.substr(1)) + "' is not a training setting");
  }
  visit_fields(c, [&j, &source](const char* path, auto& value, const Setting& s) {
    const nlohmann::json::json_pointer ptr(path);
    if (!j.contains(ptr)) return;
    try {
      data::json_fields::read_value(j.at(ptr), value, path + 1);
    } catch (const data::json_fields::FieldError& e) {
      using T = std::decay_t<decltype(value)>;
      if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
        // The setting's own range within its type's, not the type's alone: a string where a
        // batch size belongs is told "from 1 to 65536", not "from -2147483648".
        if (s.has_range()) {
          using Limits = std::numeric_limits<T>;
          const double first = s.lo_open ? s.lo + 1 : s.lo;
          const T lo = first <= static_cast<double>(Limits::min()) ? Limits::min() : static_cast<T>(first);
          const T hi = s.hi >= static_cast<double>(Limits::max()) ? Limits::max() : static_cast<T>(s.hi);
          throw Error(source + ": field '" + e.field + "': expected an integer from " + std::to_string(lo) + " to " +
                      std::to_string(hi) + ", got " + data::json_excerpt(j.at(ptr)));
        }
      }
      throw Error(source + ": field '" + e.field + "': " + e.what);
    }
  });
  check_train_config(c, source);
  return c;
}

void check_train_config(const TrainConfig& c, const std::string& source) {
  auto fail = [&source](const std::string& field, const std::string& rule, const std::string& got) {
    throw Error(source + ": field '" + field + "': " + rule + ", got " + got);
  };
  if (!is_one_of(method_names(), c.method)) {
    fail("method", "expected one of " + name_list(method_names()), "'" + c.method + "'");
  }
  if (!is_one_of(protocol_names(), c.protocol)) {
    fail("protocol", "expected one of " + name_list(protocol_names()), "'" + c.protocol + "'");
  }
  TrainConfig copy = c;
  visit_fields(copy, [&fail](const char* path, const auto& value, const Setting& s) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = static_cast<double>(value);
      const bool ok = std::isfinite(v) && (s.lo_open ? v > s.lo : v >= s.lo) && v <= s.hi;
      if (!ok) fail(path + 1, range_text(s, std::is_integral_v<T>), std::to_string(value));
    }
  });
  try {
    nn::check_device_name(c.device);
  } catch (const Error& e) {
    throw Error(source + ": field 'device': " + e.what());
  }
  try {
    nn::check_policy_config(c.policy);
  } catch (const std::invalid_argument& e) {
    throw Error(source + ": " + e.what());
  }
  if (c.batch_size % c.gradient_shards != 0) {
    fail("gradient_shards", "must divide batch_size " + std::to_string(c.batch_size),
         std::to_string(c.gradient_shards));
  }
  if (c.policy.architecture == nn::Architecture::kEquivariant && c.policy.input_size != c.buffer.observation.size_px) {
    fail("policy/input_size",
         "the equivariant network takes the observation's size (buffer/observation/size_px " +
             std::to_string(c.buffer.observation.size_px) + ")",
         std::to_string(c.policy.input_size));
  }
}

TrainConfig saved_train_config_from_json(const nlohmann::json& j, const TrainConfig& base, const std::string& source) {
  // Each field added since the first saved configs, with what the program did before it.
  static const std::vector<std::pair<std::string, nlohmann::json>> kBefore = {
      {"/policy/output", "tanh"},      {"/lr_warmup", 0},       {"/policy/field_norm", false},
      {"/norm_statistics_batches", 0}, {"/gradient_shards", 1}, {"/buffer/ts/holding", false},
      {"/buffer/ts/min_motion", 0.0},
  };
  // Where the field can go: in a damaged file whose "buffer" is a number, it is left out and
  // train_config_from_json refuses "buffer" by name.
  const auto room_for = [](const nlohmann::json& root, const std::string& path) {
    const nlohmann::json* at = &root;
    for (std::size_t begin = 1, end; (end = path.find('/', begin)) != std::string::npos; begin = end + 1) {
      if (!at->is_object()) return false;
      const auto child = at->find(path.substr(begin, end - begin));
      if (child == at->end()) return true;
      at = &*child;
    }
    return at->is_object();
  };
  nlohmann::json full = j;
  for (const auto& [path, value] : kBefore) {
    const nlohmann::json::json_pointer ptr(path);
    if (room_for(full, path) && !full.contains(ptr)) full[ptr] = value;
  }
  return train_config_from_json(full, base, source);
}

double learning_rate_at(const TrainConfig& config, int step) {
  double lr = config.lr;
  if (config.lr_warmup > 0 && step < config.lr_warmup) lr *= (step + 1.0) / config.lr_warmup;
  if (config.lr_step_every > 0) lr *= std::pow(config.lr_gamma, step / config.lr_step_every);
  return lr;
}

std::string settings_reference_markdown() {
  std::ostringstream md;
  md << "# Training settings\n\n"
        "Every setting of `seil train`, with its default under each protocol (for `--method seil`), its\n"
        "range and what it does. A `--config FILE` sets any subset of them by the same JSON paths\n"
        "(`{\"policy\": {\"n_hidden\": 32}}`); `seil config --method M --protocol P` prints them all as\n"
        "a run would use them. This page is generated by `seil config --reference` from the list the\n"
        "program reads settings with (src/seil/train/train_config.cc), and a test keeps it current.\n\n";
  const TrainConfig cpu = make_train_config("seil", "cpu"), paper = make_train_config("seil", "paper");
  const nlohmann::json cpu_j = to_json(cpu), paper_j = to_json(paper);
  md << "| setting | cpu | paper | range | what it does |\n|---|---|---|---|---|\n";
  TrainConfig walk = cpu;
  visit_fields(walk, [&](const char* path, const auto& value, const Setting& s) {
    using T = std::decay_t<decltype(value)>;
    const nlohmann::json::json_pointer ptr(path);
    std::string range;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (s.has_range()) range = range_text(s, std::is_integral_v<T>).substr(8);  // without "must be "
    } else if constexpr (std::is_enum_v<T>) {
      range = enum_names_text<T>();
    }
    md << "| `" << (path + 1) << "` | `" << cpu_j.at(ptr).dump() << "` | `" << paper_j.at(ptr).dump() << "` | " << range
       << " | " << s.what << " |\n";
  });
  md << "\n## The methods\n\n"
        "Each method's row (src/seil/train/methods.cc) and the settings in which its defaults differ\n"
        "from `seil`'s under the cpu protocol:\n\n"
        "| method | the paper's name | policy | loss | TS | settings |\n|---|---|---|---|---|---|\n";
  for (const Method& m : methods()) {
    const std::string method = m.name;
    const nlohmann::json diff = nlohmann::json::diff(cpu_j, to_json(make_train_config(method, "cpu")));
    std::string list;
    for (const auto& d : diff) {
      if (d.value("path", std::string()) == "/method") continue;
      list += (list.empty() ? "" : ", ") + std::string("`") + d["path"].get<std::string>().substr(1) + "` = `" +
              d["value"].dump() + "`";
    }
    md << "| `" << method << "` | " << m.paper_name << " | " << name_of(m.policy) << " | " << m.loss << " | "
       << (m.transition_simulation ? "yes" : "no") << " | " << (list.empty() ? "-" : list) << " |\n";
  }
  return md.str();
}

}  // namespace seil::train
