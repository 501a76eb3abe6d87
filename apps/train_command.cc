#include "train_command.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>
#include <set>

#include "command_common.h"
#include "seil/core/error.h"
#include "seil/data/demo_file.h"
#include "seil/train/trainer.h"

namespace seil::app {

TrainConfig train_config_of(const TrainOptions& o) {
  TrainConfig config = make_train_config(o.method, o.protocol);
  if (!o.config_file.empty()) {
    nlohmann::json j = read_json_file(o.config_file, "the --config file");
    // A run's own config.json works as it is, and means what that run did: fields it predates
    // take the values the program had then, not today's defaults.
    const bool saved_run = j.is_object() && j.contains("train");
    if (saved_run) {
      static const std::set<std::string> kRunKeys = {"command", "data", "out", "max_demos", "task", "train",
                                                     "simulation"};
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!kRunKeys.count(it.key())) {
          throw Error(o.config_file + ": field '" + it.key() +
                      "' is not a key of a run's config.json (training settings go inside 'train')");
        }
      }
      j = j["train"];
    }
    // The file's method and protocol, if it names them, choose the defaults it then overrides
    // (so that an ablation file can switch a method's own settings off).
    const std::string method = j.is_object() && j.contains("method") && j["method"].is_string()
                                   ? j["method"].get<std::string>() : o.method;
    const std::string protocol = j.is_object() && j.contains("protocol") && j["protocol"].is_string()
                                     ? j["protocol"].get<std::string>() : o.protocol;
    const auto& methods = method_names();
    if (std::find(methods.begin(), methods.end(), method) == methods.end()) {
      throw Error(o.config_file + ": field 'method': unknown method '" + method +
                  "' (known: seil, equi_bc, cnn_bc, cnn_bc_ts, implicit_bc)");
    }
    if (protocol != "cpu" && protocol != "paper") {
      throw Error(o.config_file + ": field 'protocol': unknown protocol '" + protocol + "' (known: cpu, paper)");
    }
    const TrainConfig base = make_train_config(method, protocol);
    config = saved_run ? saved_train_config_from_json(j, base, o.config_file)
                       : train_config_from_json(j, base, o.config_file);
  }
  if (o.steps > 0) config.steps = o.steps;
  if (o.seed >= 0) config.seed = static_cast<std::uint64_t>(o.seed);
  if (o.eval_episodes >= 0) config.eval_episodes = o.eval_episodes;
  if (o.eval_every > 0) config.eval_every = o.eval_every;
  if (o.no_rotation_aug) config.buffer.rotation.enabled = false;
  if (!o.device.empty()) config.device = o.device;
  check_train_config(config, o.config_file.empty() ? "seil train" : o.config_file + " with the flags");
  return config;
}

int demos_of(const TrainOptions& o) {
  if (o.demos > 0 || o.config_file.empty()) return o.demos;
  // A run's own config.json trains on as many demonstrations as that run did.
  const nlohmann::json j = read_json_file(o.config_file, "the --config file");
  const bool saved_run = j.is_object() && j.contains("train");
  if (!saved_run || !j.contains("max_demos")) return 0;
  if (!j["max_demos"].is_number_integer() || j["max_demos"].get<long long>() < 0) {
    throw Error(o.config_file + ": field 'max_demos': expected a non-negative integer, got " + j["max_demos"].dump());
  }
  return j["max_demos"].get<int>();
}

nlohmann::json run_train(const TrainOptions& o) {
  if (o.data.empty()) throw Error("train needs --data FILE");
  TrainRequest request;
  request.config = train_config_of(o);
  request.data = o.data;
  request.out = o.out;
  request.max_demos = demos_of(o);
  request.should_stop = interrupt_requested;
  request.log = [&o](const std::string& line) { spdlog::info("train {}: {}", o.method, line); };
  // A missing or damaged file, or one with too few demonstrations, fails before OUT is made.
  const int held = read_demo_header(o.data).num_demos;
  if (request.max_demos > held) {
    throw Error(o.data + ": --demos " + std::to_string(request.max_demos) + " but the file holds " +
                std::to_string(held) + " demonstrations");
  }
  prepare_out_dir(o.out);
  const nlohmann::json summary = train(request);
  spdlog::info("train {}: best success rate {:.2f} at step {}, last {}, {:.0f} s training + {:.0f} s evaluation",
               o.method, summary["best_success_rate"].get<double>(), summary["best_step"].get<int>(),
               summary["last_success_rate"].dump(), summary["train_seconds"].get<double>(),
               summary["eval_seconds"].get<double>());
  return summary;
}

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train a policy on demonstrations, evaluating as it goes");
  cmd->add_option("--data", o->data, "demonstration file (demos.h5)")->required();
  cmd->add_option("--method", o->method, "seil, equi_bc, cnn_bc, cnn_bc_ts or implicit_bc")->capture_default_str();
  cmd->add_option("--protocol", o->protocol, "cpu or paper")->capture_default_str();
  cmd->add_option("--config", o->config_file, "JSON file overriding any training setting");
  cmd->add_option("--out", o->out, "output folder (resumes from OUT/last.ckpt if present)")->required();
  cmd->add_option("--steps", o->steps, "gradient steps (default: the protocol's)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "seed of the network, the buffer and the batches")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--demos", o->demos, "use only the first N demonstrations")->check(CLI::PositiveNumber);
  cmd->add_option("--eval-episodes", o->eval_episodes, "episodes per evaluation")->check(CLI::NonNegativeNumber);
  cmd->add_option("--eval-every", o->eval_every, "steps between evaluations")->check(CLI::PositiveNumber);
  cmd->add_flag("--no-rotation-aug", o->no_rotation_aug, "turn the SO(2) rotation augmentation off");
  cmd->add_option("--device", o->device, "cpu or cuda (default: the --config file's, else cpu)");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace seil::app
