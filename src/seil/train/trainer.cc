#include "seil/train/trainer.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>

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

namespace seil {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void append_line(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path, std::ios::app);
  out << j.dump() << "\n";
}

torch::Tensor to_tensor(std::vector<float>& data, std::vector<int64_t> shape, const torch::Device& device) {
  return torch::from_blob(data.data(), shape, torch::kFloat32).to(device, /*non_blocking=*/false, /*copy=*/true);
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
  const CpuInfo cpu = read_cpu_info();  // for the warning and the summary
  if (config.precision == "bf16" && device.is_cpu() && !has_bf16_units(cpu)) {
    log("warning: precision bf16 on a processor without AVX512_BF16 or AMX units (" + describe(cpu) +
        "): bf16 is emulated there, about 2x slower than fp32; \"precision\": \"fp32\" in a --config trains faster");
  }

  // Demonstrations and the environment they came from.
  const DemoFileHeader header = read_demo_header(request.data);
  std::vector<Episode> demos = read_demos(request.data);
  if (request.max_demos > static_cast<int>(demos.size())) {
    throw Error(request.data + ": --demos " + std::to_string(request.max_demos) + " but the file holds " +
                std::to_string(demos.size()) + " demonstrations");
  }
  if (request.max_demos > 0) demos.resize(request.max_demos);
  const ActionLimits limits = header.limits;
  const std::string task = header.env_args.at("env_name").get<std::string>();
  const SimulationConfig sim_config = simulation_config_of_env_args(header.env_args, request.data);
  std::set<std::uint64_t> demo_seeds;
  for (const Episode& e : demos) demo_seeds.insert(e.seed);

  std::filesystem::create_directories(request.out);
  const std::string last_path = request.out + "/last.ckpt", best_path = request.out + "/best.ckpt";
  const std::string metrics_path = request.out + "/metrics.jsonl";
  const std::string diagnostics_path = request.out + "/diagnostics.jsonl";

  torch::manual_seed(config.seed);
  CheckpointMeta meta;
  meta.config = config;
  meta.limits = limits;
  meta.task = task;
  meta.data = request.data;
  meta.simulation = simulation_config_json(sim_config);
  Rng batch_rng(derive_seed(config.seed, 7));
  std::shared_ptr<nn::PolicyImpl> policy;
  std::optional<LoadedCheckpoint> saved;
  if (std::filesystem::exists(last_path)) {
    saved = load_checkpoint(last_path, device);
    const std::string field = config_mismatch(saved->meta.config, config);
    if (!field.empty()) {
      throw Error(last_path + ": made with a different config (field '" + field.substr(1) +
                  "'): use another --out to start afresh");
    }
    policy = saved->policy;
    meta = saved->meta;
    meta.config = config;
    meta.demo_seeds.clear();  // a checkpoint older than the key has none: set below
    batch_rng.set_state(meta.batch_rng_state);
    if (saved->torch_rng_state.defined()) set_torch_rng_state(saved->torch_rng_state);
    log("resuming from " + last_path + " at step " + std::to_string(meta.step));
  } else {
    policy = nn::make_policy(config.policy);
    policy->to(device);
    std::filesystem::remove(metrics_path);
    std::filesystem::remove(diagnostics_path);
  }
  for (const Episode& e : demos) meta.demo_seeds.push_back(e.seed);
  torch::optim::Adam optimizer(policy->parameters(),
                               torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay));
  if (saved && saved->optimizer) optimizer.load(*saved->optimizer);
  saved.reset();
  RunConfig run_config;
  run_config.data = request.data;
  run_config.out = request.out;
  run_config.max_demos = request.max_demos;
  run_config.task = task;
  run_config.train = to_json(config);
  run_config.simulation = simulation_config_json(sim_config);
  write_json(request.out + "/config.json", run_config);

  const auto build_start = Clock::now();
  const TrainingBuffer buffer(demos, config.buffer, limits, sim_config.workspace);
  const double build_seconds = seconds_since(build_start);
  {
    const SimulationCounts& c = buffer.counts();
    log(fmt::format("buffer: {} samples from {} demos ({} expert, {} simulated, {} balanced) in {:.1f} s, {:.0f} MB",
                    buffer.size(), demos.size(), c.expert, c.simulated, c.balanced, build_seconds,
                    buffer.memory_bytes() / 1e6));
  }

  Environment env(make_task(task), sim_config);
  // Evaluation episodes on one worker per training thread (each inference then on one).
  const EnvironmentPool eval_envs(env, worker_count(config.threads, config.eval_episodes));
  const PolicyRunner runner(policy, config.buffer.observation, config.buffer.fusion, limits, device, config.precision);
  EvalOptions eval_options;
  eval_options.episodes = config.eval_episodes;
  eval_options.seed = config.eval_seed;
  eval_options.excluded_seeds = demo_seeds;
  eval_options.on_episode_start = [&runner](std::uint64_t seed) { runner.begin_episode(seed); };

  const auto train_start = Clock::now();
  const double seconds_before = meta.train_seconds;  // of earlier processes of a resumed run
  auto checkpoint = [&](const std::string& path) {
    meta.batch_rng_state = batch_rng.state();
    meta.train_seconds = seconds_before + seconds_since(train_start);
    save_checkpoint(path, meta, *policy, &optimizer);
  };
  auto run_evaluation = [&]() {
    // Evaluation must not disturb the training streams: the implicit policy samples.
    const torch::Tensor rng_state = torch_rng_state();
    policy->eval();
    const EvalResult r = evaluate(
        eval_envs.envs(), [&runner](const Observation& o) { return runner(o); }, eval_options);
    policy->train();
    set_torch_rng_state(rng_state);
    const EvalRecord e{meta.step, r.success_rate, r.successes, r.episodes, r.mean_steps, r.seconds};
    meta.evals.push_back(e);
    append_line(metrics_path, metrics_eval_line(e));
    log(fmt::format("eval at step {}: {}/{} successes ({:.0f} %), {:.1f} steps, {:.0f} s", meta.step, r.successes,
                    r.episodes, 100 * r.success_rate, r.mean_steps, r.seconds));
    if (r.success_rate > meta.best_success_rate) {
      meta.best_success_rate = r.success_rate;
      meta.best_step = meta.step;
      checkpoint(best_path);
    }
  };

  policy->train();
  Batch batch;
  double loss_sum = 0.0;
  int loss_count = 0;
  const int start_step = meta.step;
  while (meta.step < config.steps) {
    if (request.should_stop && request.should_stop()) {
      checkpoint(last_path);
      throw Error("interrupted at step " + std::to_string(meta.step) + ": " + last_path +
                  " saved; run the same command again to resume");
    }
    nn::set_lr(optimizer, learning_rate_at(config, meta.step));  // config.lr itself without a schedule
    buffer.fill_batch(&batch, config.batch_size, batch_rng);
    const torch::Tensor images = to_tensor(batch.images, {batch.size, 2, batch.height, batch.width}, device);
    const torch::Tensor actions = to_tensor(batch.actions, {batch.size, 5}, device);
    const torch::Tensor loss = nn::train_step(*policy, optimizer, images, actions, config.precision);
    ++meta.step;
    if (request.diagnose_every > 0 && (meta.step % request.diagnose_every == 0 || meta.step == 1)) {
      if (auto record = training_diagnostics(*policy, images, actions, config, meta.step)) {
        append_line(diagnostics_path, *record);
      }
    }
    loss_sum += loss.item<double>();
    ++loss_count;
    if (meta.step % config.log_every == 0 || meta.step == config.steps) {
      const double elapsed = seconds_since(train_start);
      const double per_step = elapsed / (meta.step - start_step);
      append_line(metrics_path, metrics_loss_line(meta.step, loss_sum / loss_count));
      log(fmt::format("step {}/{}  loss {:.5f}  {:.0f} ms/step  {:.0f} s elapsed", meta.step, config.steps,
                      loss_sum / loss_count, 1000 * per_step, elapsed));
      loss_sum = 0.0;
      loss_count = 0;
    }
    if (meta.step % config.eval_every == 0 || meta.step == config.steps) {
      if (config.norm_statistics_batches > 0) {
        // Its own stream, a function of the step: the training batches and a resume are untouched.
        Rng stats_rng(derive_seed(derive_seed(config.seed, 13), static_cast<std::uint64_t>(meta.step)));
        Batch stats_batch;
        nn::recompute_norm_statistics(
            *policy,
            [&] {
              buffer.fill_batch(&stats_batch, config.batch_size, stats_rng);
              return std::make_pair(
                  to_tensor(stats_batch.images, {stats_batch.size, 2, stats_batch.height, stats_batch.width}, device),
                  to_tensor(stats_batch.actions, {stats_batch.size, 5}, device));
            },
            config.norm_statistics_batches, config.precision);
      }
      if (config.eval_episodes > 0) run_evaluation();
      checkpoint(last_path);
    }
  }
  const double train_seconds = seconds_before + seconds_since(train_start);
  const SimulationCounts& c = buffer.counts();
  TrainSummary summary;
  summary.method = config.method;
  summary.protocol = config.protocol;
  summary.task = task;
  summary.demos = static_cast<int>(demos.size());
  summary.demo_seeds = meta.demo_seeds;
  summary.steps = meta.step;
  for (const EvalRecord& e : meta.evals) {
    summary.evals.push_back({e.step, e.success_rate});
    summary.eval_seconds += e.seconds;
  }
  summary.best_success_rate = meta.best_success_rate;
  summary.best_step = meta.best_step;
  if (!meta.evals.empty()) summary.last_success_rate = meta.evals.back().success_rate;
  summary.train_seconds = train_seconds;
  summary.peak_rss_mb = peak_resident_mb();
  summary.cpu = describe(cpu);
  summary.buffer = {buffer.size(),        c.expert,           c.simulated,   c.balanced,           c.rejected_workspace,
                    c.rejected_collision, c.rejected_holding, build_seconds, buffer.memory_bytes()};
  summary.checkpoints = {best_path, last_path};
  write_json(request.out + "/summary.json", summary);
  return summary;
}

}  // namespace seil
