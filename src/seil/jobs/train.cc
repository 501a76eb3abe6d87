#include "seil/jobs/train.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <thread>
#include <utility>

#include "seil/core/environment.h"
#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/experiment/child_process.h"
#include "seil/train/run_files.h"
#include "seil/train/trainer.h"

namespace seil::jobs {

namespace {

// A --config file: a bare override object, or a run's own config.json (its settings under 'train').
struct ConfigFile {
  nlohmann::json train;
  bool saved_run = false;
  std::optional<int> max_demos;  // a saved run records how many demonstrations it trained on
};

ConfigFile read_config_file(const std::string& path) {
  ConfigFile file;
  nlohmann::json j = data::read_json_file(path, "the --config file");
  file.saved_run = j.is_object() && j.contains("train");
  if (!file.saved_run) {
    file.train = std::move(j);
    return file;
  }
  train::RunConfig run = train::run_config_of(j, path);
  if (j.contains("max_demos")) file.max_demos = run.max_demos;
  file.train = std::move(run.train);
  return file;
}

// The defaults a file's settings override: its own method and protocol, if it names them (so that
// an ablation file can switch a method's own settings off), else the flags'.
train::TrainConfig base_of(const nlohmann::json& train, const TrainOptions& o) {
  auto named = [&train](const char* key, const std::string& otherwise) {
    return train.is_object() && train.contains(key) && train[key].is_string() ? train[key].get<std::string>()
                                                                              : otherwise;
  };
  train::TrainConfig base;
  try {
    train::apply_method(named("method", o.method), &base);
  } catch (const Error& e) {
    throw Error(o.config_file + ": field 'method': " + e.what());
  }
  try {
    train::apply_protocol(named("protocol", o.protocol), &base);
  } catch (const Error& e) {
    throw Error(o.config_file + ": field 'protocol': " + e.what());
  }
  return base;
}

}  // namespace

TrainSetup train_setup_of(const TrainOptions& o) {
  TrainSetup setup{train::make_train_config(o.method, o.protocol), o.demos};
  ConfigFile file;
  if (!o.config_file.empty()) {
    file = read_config_file(o.config_file);
    const train::TrainConfig base = base_of(file.train, o);
    // A run's own config.json works as it is, and means what that run did: fields it predates
    // take the values the program had then, not today's defaults.
    setup.config = file.saved_run ? train::saved_train_config_from_json(file.train, base, o.config_file)
                                  : train::train_config_from_json(file.train, base, o.config_file);
  }
  train::TrainConfig& config = setup.config;
  if (o.steps > 0) config.steps = o.steps;
  if (o.seed) config.seed = *o.seed;
  if (o.eval_episodes >= 0) config.eval_episodes = o.eval_episodes;
  if (o.eval_every > 0) config.eval_every = o.eval_every;
  if (o.no_rotation_aug) config.buffer.rotation.enabled = false;
  if (!o.device.empty()) config.device = o.device;
  // Under Slurm the allocation decides how many threads a run may use (threads do not change
  // what a run learns, so a resumed or requeued run may get another count).
  if (const std::optional<int> cpus = environment_int("SLURM_CPUS_PER_TASK", 1, 1024)) config.threads = *cpus;
  train::check_train_config(config, o.config_file.empty() ? "seil train" : o.config_file + " with the flags");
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

namespace {

// This process's command line without its --nproc flag.
std::vector<std::string> command_line_without_nproc() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string a; std::getline(in, a, '\0');) args.push_back(a);
  std::vector<std::string> kept = {experiment::self_executable()};
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--nproc") {
      ++i;
    } else if (args[i].rfind("--nproc=", 0) != 0) {
      kept.push_back(args[i]);
    }
  }
  return kept;
}

// A TCP port on 127.0.0.1 that nothing listens on now, for rank 0's rendezvous store.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size) != 0) {
    if (fd >= 0) ::close(fd);
    throw Error(std::string("--nproc: cannot find a free port on 127.0.0.1: ") + std::strerror(errno));
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

// `seil train --nproc N`: N processes of this command on this machine, in torchrun's
// convention; rank 0 prints and writes, rank K > 0 logs to OUT/rank_K.log. The first rank to
// fail stops the others.
train::TrainSummary launch_ranks(const TrainOptions& o) {
  data::read_demo_header(o.data);  // a missing or damaged file fails here, once
  prepare_out_dir(o.out);
  const std::vector<std::string> argv = command_line_without_nproc();
  const std::string port = std::to_string(free_port());
  std::map<pid_t, int> ranks;
  for (int r = 0; r < o.nproc; ++r) {
    const std::string rank = std::to_string(r);
    const pid_t pid = experiment::start_process(
        argv, r == 0 ? "" : o.out + "/rank_" + rank + ".log",
        {"RANK=" + rank, "LOCAL_RANK=" + rank, "WORLD_SIZE=" + std::to_string(o.nproc),
         "LOCAL_WORLD_SIZE=" + std::to_string(o.nproc), "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" + port});
    ranks[pid] = r;
  }
  bool forwarded = false;
  std::string failure;
  while (!ranks.empty()) {
    int code = 0;
    const pid_t done = experiment::poll_child(&code);
    if (done > 0 && ranks.count(done) > 0) {
      const int r = ranks[done];
      ranks.erase(done);
      if (code != 0 && failure.empty()) {
        failure = "rank " + std::to_string(r) + " exited with " + std::to_string(code) +
                  (r == 0 ? "" : " (its log: " + o.out + "/rank_" + std::to_string(r) + ".log)");
        for (const auto& [pid, other] : ranks) ::kill(pid, SIGTERM);
      }
      continue;
    }
    if (interrupt_requested() && !forwarded) {
      for (const auto& [pid, r] : ranks) ::kill(pid, SIGTERM);  // every rank stops after the same step
      forwarded = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!failure.empty()) throw Error("train --nproc " + std::to_string(o.nproc) + ": " + failure);
  return train::read_train_summary(o.out + "/summary.json");
}

}  // namespace

train::TrainSummary run_train(const TrainOptions& o) {
  if (o.data.empty()) throw Error("train needs --data FILE");
  if (o.nproc < 1) throw Error("--nproc must be at least 1, got " + std::to_string(o.nproc));
  if (o.nproc > 1) {
    if (std::getenv("WORLD_SIZE") != nullptr) {
      throw Error("--nproc and a launcher's WORLD_SIZE both given: use one of them");
    }
    return launch_ranks(o);
  }
  TrainSetup setup = train_setup_of(o);
  train::TrainRequest request;
  request.config = std::move(setup.config);
  request.data = o.data;
  request.out = o.out;
  request.max_demos = setup.max_demos;
  request.diagnose_every = o.diagnose_every;
  request.should_stop = interrupt_requested;
  request.process_group = train::process_group_from_environment();
  const bool main_rank = !request.process_group || request.process_group->rank == 0;
  const std::string who = request.process_group ? " rank " + std::to_string(request.process_group->rank) : "";
  request.log = [&o, who](const std::string& line) { spdlog::info("train {}{}: {}", o.method, who, line); };
  if (request.process_group) {
    // The ranks on one machine share its cores.
    const int here = environment_int("LOCAL_WORLD_SIZE", 1, 65536).value_or(1);
    request.config.threads = std::max(1, request.config.threads / here);
  }
  // A missing or damaged file, or one with too few demonstrations, fails before OUT is made.
  const int held = data::read_demo_header(o.data).num_demos;
  if (request.max_demos > held) {
    throw Error(o.data + ": --demos " + std::to_string(request.max_demos) + " but the file holds " +
                std::to_string(held) + " demonstrations");
  }
  // Rank 0 writes the folder and holds it; the other ranks only read its checkpoint.
  const OutDirLock lock = main_rank ? lock_out_dir(o.out, "seil train") : OutDirLock();
  if (!main_rank) prepare_out_dir(o.out);
  const train::TrainSummary summary = train::train(request);
  spdlog::info("train {}: best success rate {:.2f} at step {}, last {}, {:.0f} s training + {:.0f} s evaluation",
               o.method, summary.best_success_rate, summary.best_step,
               summary.last_success_rate ? std::to_string(*summary.last_success_rate).substr(0, 4) : "none",
               summary.train_seconds, summary.eval_seconds);
  return summary;
}

}  // namespace seil::jobs
