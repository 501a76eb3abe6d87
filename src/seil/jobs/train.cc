#include "seil/jobs/train.h"

#include <spdlog/spdlog.h>

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <utility>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/train/run_files.h"
#include "seil/train/trainer.h"

namespace seil {

namespace {

// A --config file: a bare override object, or a run's own config.json (its settings under 'train').
struct ConfigFile {
  nlohmann::json train;
  bool saved_run = false;
  std::optional<int> max_demos;  // a saved run records how many demonstrations it trained on
};

ConfigFile read_config_file(const std::string& path) {
  ConfigFile file;
  nlohmann::json j = read_json_file(path, "the --config file");
  file.saved_run = j.is_object() && j.contains("train");
  if (!file.saved_run) {
    file.train = std::move(j);
    return file;
  }
  RunConfig run = run_config_of(j, path);
  if (j.contains("max_demos")) file.max_demos = run.max_demos;
  file.train = std::move(run.train);
  return file;
}

// The defaults a file's settings override: its own method and protocol, if it names them (so that
// an ablation file can switch a method's own settings off), else the flags'.
TrainConfig base_of(const nlohmann::json& train, const TrainOptions& o) {
  auto named = [&train](const char* key, const std::string& otherwise) {
    return train.is_object() && train.contains(key) && train[key].is_string() ? train[key].get<std::string>()
                                                                              : otherwise;
  };
  TrainConfig base;
  try {
    apply_method(named("method", o.method), &base);
  } catch (const Error& e) {
    throw Error(o.config_file + ": field 'method': " + e.what());
  }
  try {
    apply_protocol(named("protocol", o.protocol), &base);
  } catch (const Error& e) {
    throw Error(o.config_file + ": field 'protocol': " + e.what());
  }
  return base;
}

}  // namespace

TrainSetup train_setup_of(const TrainOptions& o) {
  TrainSetup setup{make_train_config(o.method, o.protocol), o.demos};
  ConfigFile file;
  if (!o.config_file.empty()) {
    file = read_config_file(o.config_file);
    const TrainConfig base = base_of(file.train, o);
    // A run's own config.json works as it is, and means what that run did: fields it predates
    // take the values the program had then, not today's defaults.
    setup.config = file.saved_run ? saved_train_config_from_json(file.train, base, o.config_file)
                                  : train_config_from_json(file.train, base, o.config_file);
  }
  TrainConfig& config = setup.config;
  if (o.steps > 0) config.steps = o.steps;
  if (o.seed) config.seed = *o.seed;
  if (o.eval_episodes >= 0) config.eval_episodes = o.eval_episodes;
  if (o.eval_every > 0) config.eval_every = o.eval_every;
  if (o.no_rotation_aug) config.buffer.rotation.enabled = false;
  if (!o.device.empty()) config.device = o.device;
  // Under Slurm the allocation decides how many threads a run may use (threads do not change
  // what a run learns, so a resumed or requeued run may get another count).
  if (const char* cpus = std::getenv("SLURM_CPUS_PER_TASK")) {
    int n = 0;
    const char* end = cpus + std::strlen(cpus);
    const auto [ptr, ec] = std::from_chars(cpus, end, n);
    if (ec != std::errc() || ptr != end || n < 1) {
      throw Error(std::string("SLURM_CPUS_PER_TASK: expected a positive integer, got '") + cpus + "'");
    }
    config.threads = n;
  }
  check_train_config(config, o.config_file.empty() ? "seil train" : o.config_file + " with the flags");
  // A run's own config.json trains on as many demonstrations as that run did, unless --demos
  // says otherwise.
  if (o.demos <= 0 && file.max_demos) {
    if (*file.max_demos < 0) {
      throw Error(o.config_file + ": field 'max_demos': expected 0 (all) or a positive count, got " +
                  std::to_string(*file.max_demos));
    }
    setup.max_demos = *file.max_demos;
  }
  return setup;
}

TrainSummary run_train(const TrainOptions& o) {
  if (o.data.empty()) throw Error("train needs --data FILE");
  TrainSetup setup = train_setup_of(o);
  TrainRequest request;
  request.config = std::move(setup.config);
  request.data = o.data;
  request.out = o.out;
  request.max_demos = setup.max_demos;
  request.diagnose_every = o.diagnose_every;
  request.should_stop = interrupt_requested;
  request.log = [&o](const std::string& line) { spdlog::info("train {}: {}", o.method, line); };
  // A missing or damaged file, or one with too few demonstrations, fails before OUT is made.
  const int held = read_demo_header(o.data).num_demos;
  if (request.max_demos > held) {
    throw Error(o.data + ": --demos " + std::to_string(request.max_demos) + " but the file holds " +
                std::to_string(held) + " demonstrations");
  }
  const OutDirLock lock = lock_out_dir(o.out, "seil train");
  const TrainSummary summary = train(request);
  spdlog::info("train {}: best success rate {:.2f} at step {}, last {}, {:.0f} s training + {:.0f} s evaluation",
               o.method, summary.best_success_rate, summary.best_step,
               summary.last_success_rate ? std::to_string(*summary.last_success_rate).substr(0, 4) : "none",
               summary.train_seconds, summary.eval_seconds);
  return summary;
}

}  // namespace seil
