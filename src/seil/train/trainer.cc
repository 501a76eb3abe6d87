#include "seil/train/trainer.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

#include "seil/core/atomic_file.h"
#include "seil/core/cpu_info.h"
#include "seil/core/error.h"
#include "seil/core/peak_memory.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/eval/evaluator.h"
#include "seil/eval/policy_runner.h"
#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/episode_workers.h"
#include "seil/tasks/registry.h"
#include "seil/train/checkpoint.h"
#include "seil/train/training_diagnostics.h"

namespace seil::train {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void append_line(const std::string& path, const nlohmann::json& j) { append_record(path, j.dump()); }

torch::Tensor to_tensor(std::vector<float>& data, std::vector<int64_t> shape, const torch::Device& device) {
  return torch::from_blob(data.data(), shape, torch::kFloat32).to(device, /*non_blocking=*/false, /*copy=*/true);
}

// The shards of the batch's gradient one rank computes in turn: gradient_shards, but at least one
// per rank, split evenly over the ranks.
int gradient_shards_per_rank(const TrainConfig& config, const DataParallel* parallel) {
  const int ranks = parallel ? parallel->world_size() : 1;
  const int shards = std::max(config.gradient_shards, ranks);
  if (shards % ranks != 0 || config.batch_size % shards != 0) {
    throw Error("gradient_shards " + std::to_string(config.gradient_shards) + " over " + std::to_string(ranks) +
                " processes: it must be a multiple of the process count that divides batch_size " +
                std::to_string(config.batch_size));
  }
  return shards / ranks;
}

// What the run learns from: the demonstrations and the environment they came from.
struct TrainingInputs {
  std::vector<Episode> demos;
  ActionLimits limits;
  std::string task;
  sim::SimulationConfig simulation;
  std::set<std::uint64_t> demo_seeds;
};

TrainingInputs load_inputs(const TrainRequest& request) {
  const data::DemoFileHeader header = data::read_demo_header(request.data);
  TrainingInputs in;
  in.demos = data::read_demos(request.data);
  if (request.max_demos > static_cast<int>(in.demos.size())) {
    throw Error(request.data + ": --demos " + std::to_string(request.max_demos) + " but the file holds " +
                std::to_string(in.demos.size()) + " demonstrations");
  }
  if (request.max_demos > 0) in.demos.resize(request.max_demos);
  in.limits = header.limits;
  in.task = header.env_args.at("env_name").get<std::string>();
  in.simulation = sim::simulation_config_of_env_args(header.env_args, request.data);
  for (const Episode& e : in.demos) in.demo_seeds.insert(e.seed);
  return in;
}

// The run's folder and files.
struct RunPaths {
  std::string last, best, metrics, diagnostics;
  explicit RunPaths(const std::string& out)
      : last(out + "/last.ckpt"),
        best(out + "/best.ckpt"),
        metrics(out + "/metrics.jsonl"),
        diagnostics(out + "/diagnostics.jsonl") {}
};

// What a checkpoint restores: the weights, the optimiser, both random streams, the step and
// the evaluations so far.
struct TrainingState {
  CheckpointMeta meta;
  std::shared_ptr<nn::PolicyImpl> policy;
  std::unique_ptr<torch::optim::Adam> optimizer;
  Rng batch_rng{0};
};

// A fresh run, or the one OUT/last.ckpt left, which must have been made with the same config.
TrainingState start_or_resume(const TrainRequest& request, const TrainingInputs& in, const RunPaths& paths,
                              const torch::Device& device, const std::function<void(const std::string&)>& log,
                              bool writes) {
  const TrainConfig& config = request.config;
  torch::manual_seed(config.seed);
  TrainingState state;
  state.meta.config = config;
  state.meta.limits = in.limits;
  state.meta.task = in.task;
  state.meta.data = request.data;
  state.meta.simulation = sim::simulation_config_json(in.simulation);
  state.batch_rng = Rng(derive_seed(config.seed, 7));
  std::optional<LoadedCheckpoint> saved;
  if (std::filesystem::exists(paths.last)) {
    saved = load_checkpoint(paths.last, device);
    const std::string field = config_mismatch(saved->meta.config, config);
    if (!field.empty()) {
      throw Error(paths.last + ": made with a different config (field '" + field.substr(1) +
                  "'): use another --out to start afresh");
    }
    state.policy = saved->policy;
    state.meta = saved->meta;
    state.meta.config = config;
    state.meta.demo_seeds.clear();  // a checkpoint older than the key has none: set below
    state.batch_rng.set_state(state.meta.batch_rng_state);
    if (saved->torch_rng_state.defined()) set_torch_rng_state(saved->torch_rng_state);
    log("resuming from " + paths.last + " at step " + std::to_string(state.meta.step));
  } else {
    state.policy = nn::make_policy(config.policy);
    state.policy->to(device);
    if (writes) {
      std::filesystem::remove(paths.metrics);
      std::filesystem::remove(paths.diagnostics);
    }
  }
  for (const Episode& e : in.demos) state.meta.demo_seeds.push_back(e.seed);
  state.optimizer = std::make_unique<torch::optim::Adam>(
      state.policy->parameters(), torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay));
  if (saved && saved->optimizer) state.optimizer->load(*saved->optimizer);
  return state;
}

void write_run_config(const TrainRequest& request, const TrainingInputs& in) {
  RunConfig run_config;
  run_config.data = request.data;
  run_config.out = request.out;
  run_config.max_demos = request.max_demos;
  run_config.task = in.task;
  run_config.train = to_json(request.config);
  run_config.simulation = sim::simulation_config_json(in.simulation);
  data::write_json(request.out + "/config.json", run_config);
}

// The gradient steps from the state's step to config.steps, with the evaluations and
// checkpoints on the way; returns the wall time of the run, over all its processes.
double run_steps(const TrainRequest& request, const TrainingInputs& in, const data::TrainingBuffer& buffer,
                 const RunPaths& paths, const torch::Device& device, TrainingState& state,
                 const std::function<void(const std::string&)>& log, DataParallel* parallel) {
  const bool writes = parallel == nullptr || parallel->is_main();
  const TrainConfig& config = request.config;
  CheckpointMeta& meta = state.meta;
  nn::PolicyImpl& policy = *state.policy;
  tasks::Environment env(tasks::make_task(in.task), in.simulation);
  // Evaluation episodes on one worker per training thread (each inference then on one).
  const tasks::EnvironmentPool eval_envs(env, tasks::worker_count(config.threads, config.eval_episodes));
  const eval::PolicyRunner runner(state.policy, config.buffer.observation, config.buffer.fusion, in.limits, device,
                                  config.precision);
  eval::EvalOptions eval_options;
  eval_options.episodes = config.eval_episodes;
  eval_options.seed = config.eval_seed;
  eval_options.excluded_seeds = in.demo_seeds;
  eval_options.on_episode_start = [&runner](std::uint64_t seed) { runner.begin_episode(seed); };

  const auto train_start = Clock::now();
  const double seconds_before = meta.train_seconds;  // of earlier processes of a resumed run
  auto checkpoint = [&](const std::string& path) {
    meta.batch_rng_state = state.batch_rng.state();
    meta.train_seconds = seconds_before + seconds_since(train_start);
    if (writes) save_checkpoint(path, meta, policy, state.optimizer.get());
  };
  auto run_evaluation = [&]() {
    // Evaluation must not disturb the training streams: the implicit policy samples.
    const torch::Tensor rng_state = torch_rng_state();
    policy.eval();
    const eval::EvalResult r = eval::evaluate(
        eval_envs.envs(), [&runner](const Observation& o) { return runner(o); }, eval_options);
    policy.train();
    set_torch_rng_state(rng_state);
    const EvalRecord e{meta.step, r.success_rate, r.successes, r.episodes, r.mean_steps, r.seconds};
    meta.evals.push_back(e);
    append_line(paths.metrics, metrics_eval_line(e));
    log(fmt::format("eval at step {}: {}/{} successes ({:.0f} %), {:.1f} steps, {:.0f} s", meta.step, r.successes,
                    r.episodes, 100 * r.success_rate, r.mean_steps, r.seconds));
    if (r.success_rate > meta.best_success_rate) {
      meta.best_success_rate = r.success_rate;
      meta.best_step = meta.step;
      checkpoint(paths.best);
    }
  };
  auto tensors = [&device](data::Batch& b) {
    return std::make_pair(to_tensor(b.images, {b.size, 2, b.height, b.width}, device),
                          to_tensor(b.actions, {b.size, 5}, device));
  };

  policy.train();
  data::Batch batch;
  double loss_sum = 0.0;
  int loss_count = 0;
  const int start_step = meta.step;
  const auto [shard_begin, shard_end] =
      parallel ? parallel->shard(config.batch_size) : std::make_pair(0, config.batch_size);
  std::function<void()> average;
  if (parallel) average = [&] { parallel->average_gradients(policy); };
  const int local_shards = gradient_shards_per_rank(config, parallel);
  bool stop = request.should_stop && request.should_stop();
  while (meta.step < config.steps) {
    if (stop) {
      checkpoint(paths.last);
      if (parallel) parallel->barrier();  // the others wait for rank 0's checkpoint
      throw Error("interrupted at step " + std::to_string(meta.step) + ": " + paths.last +
                  " saved; run the same command again to resume");
    }
    nn::set_lr(*state.optimizer, learning_rate_at(config, meta.step));  // config.lr itself without a schedule
    buffer.fill_batch(&batch, config.batch_size, state.batch_rng, shard_begin, shard_end);
    const auto [images, actions] = tensors(batch);
    torch::Tensor loss =
        nn::train_step(policy, *state.optimizer, images, actions, config.precision, average, local_shards);
    stop = request.should_stop && request.should_stop();
    if (parallel) {
      // One small all-reduce per step: the global batch's loss, and whether any rank was asked
      // to stop, so that every rank stops after the same step.
      const std::vector<double> sums = parallel->sum({loss.item<double>(), stop ? 1.0 : 0.0});
      loss = torch::tensor(sums[0] / parallel->world_size());
      stop = sums[1] > 0;
    }
    ++meta.step;
    if (request.diagnose_every > 0 && (meta.step % request.diagnose_every == 0 || meta.step == 1)) {
      if (auto record = training_diagnostics(policy, images, actions, config, meta.step); record && writes) {
        append_line(paths.diagnostics, *record);
      }
    }
    loss_sum += loss.item<double>();
    ++loss_count;
    if (meta.step % config.log_every == 0 || meta.step == config.steps) {
      const double elapsed = seconds_since(train_start);
      const double per_step = elapsed / (meta.step - start_step);
      if (writes) append_line(paths.metrics, metrics_loss_line(meta.step, loss_sum / loss_count));
      log(fmt::format("step {}/{}  loss {:.5f}  {:.0f} ms/step  {:.0f} s elapsed", meta.step, config.steps,
                      loss_sum / loss_count, 1000 * per_step, elapsed));
      loss_sum = 0.0;
      loss_count = 0;
    }
    if (meta.step % config.eval_every == 0 || meta.step == config.steps) {
      if (config.norm_statistics_batches > 0 && writes) {
        // Its own stream, a function of the step: the training batches and a resume are untouched.
        Rng stats_rng(derive_seed(derive_seed(config.seed, 13), static_cast<std::uint64_t>(meta.step)));
        data::Batch stats_batch;
        nn::recompute_norm_statistics(
            policy,
            [&] {
              buffer.fill_batch(&stats_batch, config.batch_size, stats_rng);
              return tensors(stats_batch);
            },
            config.norm_statistics_batches, config.precision);
      }
      if (config.eval_episodes > 0 && writes) run_evaluation();
      checkpoint(paths.last);
      if (parallel) parallel->barrier();
    }
  }
  return seconds_before + seconds_since(train_start);
}

TrainSummary summarise(const TrainConfig& config, const TrainingInputs& in, const CheckpointMeta& meta,
                       const data::TrainingBuffer& buffer, double build_seconds, double train_seconds,
                       const RunPaths& paths) {
  const augment::SimulationCounts& c = buffer.counts();
  TrainSummary summary;
  summary.method = config.method;
  summary.protocol = config.protocol;
  summary.task = in.task;
  summary.demos = static_cast<int>(in.demos.size());
  summary.demo_seeds = meta.demo_seeds;
  summary.steps = meta.step;
  for (const EvalRecord& e : meta.evals) {
    summary.evals.push_back(e.point());
    summary.eval_seconds += e.seconds;
  }
  summary.best_success_rate = meta.best_success_rate;
  summary.best_step = meta.best_step;
  if (!meta.evals.empty()) summary.last_success_rate = meta.evals.back().success_rate;
  summary.train_seconds = train_seconds;
  summary.peak_rss_mb = peak_resident_mb();
  summary.cpu = describe(read_cpu_info());
  summary.buffer = {buffer.size(),        c.expert,           c.simulated, c.balanced,    c.rejected_workspace,
                    c.rejected_collision, c.rejected_holding, c.pauses,    build_seconds, buffer.memory_bytes()};
  summary.checkpoints = {paths.best, paths.last};
  return summary;
}

}  // namespace

TrainSummary train(const TrainRequest& request) {
  const TrainConfig& config = request.config;
  auto log = [&request](const std::string& line) {
    if (request.log) request.log(line);
  };
  check_train_config(config, "train");
  torch::set_num_threads(config.threads);
  nn::set_flush_denormal_on_all_threads(true);
  const torch::Device device = nn::usable_device(config.device, "train");
  if (config.precision == nn::Precision::kBf16 && device.is_cpu() && !has_bf16_units(read_cpu_info())) {
    log("warning: precision bf16 on a processor without AVX512_BF16 or AMX units (" + describe(read_cpu_info()) +
        "): bf16 is emulated there, about 2x slower than fp32; \"precision\": \"fp32\" in a --config trains faster");
  }

  std::unique_ptr<DataParallel> parallel;
  if (request.process_group) {
    // A generous bound: the other ranks wait at a barrier while rank 0 evaluates.
    parallel = std::make_unique<DataParallel>(*request.process_group, std::chrono::minutes(30));
    parallel->shard(config.batch_size);  // refuses a batch that does not split evenly, on every rank
    gradient_shards_per_rank(config, parallel.get());
  }
  const bool writes = parallel == nullptr || parallel->is_main();
  const TrainingInputs in = load_inputs(request);
  std::filesystem::create_directories(request.out);
  const RunPaths paths(request.out);
  TrainingState state = start_or_resume(request, in, paths, device, log, writes);
  if (parallel) parallel->broadcast(*state.policy);
  if (writes) write_run_config(request, in);

  const auto build_start = Clock::now();
  const data::TrainingBuffer buffer = [&] {
    try {
      return data::TrainingBuffer(in.demos, config.buffer, in.limits, in.simulation.workspace);
    } catch (const Error& e) {
      throw Error(request.data + ": " + e.what());
    }
  }();
  const double build_seconds = seconds_since(build_start);
  const augment::SimulationCounts& c = buffer.counts();
  log(fmt::format(
      "buffer: {} samples from {} demos ({} expert, {} simulated, {} balanced; {} pauses) in {:.1f} s, {:.0f} MB",
      buffer.size(), in.demos.size(), c.expert, c.simulated, c.balanced, c.pauses, build_seconds,
      buffer.memory_bytes() / 1e6));

  const double train_seconds = run_steps(request, in, buffer, paths, device, state, log, parallel.get());
  const TrainSummary summary = summarise(config, in, state.meta, buffer, build_seconds, train_seconds, paths);
  if (writes) data::write_json(request.out + "/summary.json", summary);
  return summary;
}

}  // namespace seil::train
