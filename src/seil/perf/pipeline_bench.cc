#include "seil/perf/pipeline_bench.h"

#include <fmt/format.h>
#include <torch/cuda.h>
#include <torch/torch.h>
#include <torch/version.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "seil/augment/rotation_augmentation.h"
#include "seil/augment/transition_simulation.h"
#include "seil/core/cpu_info.h"
#include "seil/data/training_buffer.h"
#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"
#include "seil/obs/projection.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/train/train_config.h"

namespace seil {

double median_call_ms(const std::function<void()>& fn, int repeats, double min_seconds) {
  using Clock = std::chrono::steady_clock;
  fn();  // warm-up: first-touch allocations, caches, lazily built kernels
  std::vector<double> per_call;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const auto start = Clock::now();
    int calls = 0;
    double seconds = 0.0;
    do {
      fn();
      ++calls;
      seconds = std::chrono::duration<double>(Clock::now() - start).count();
    } while (seconds < min_seconds);
    per_call.push_back(1000.0 * seconds / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  const std::size_t n = per_call.size();
  return n % 2 ? per_call[n / 2] : 0.5 * (per_call[n / 2 - 1] + per_call[n / 2]);
}

namespace {

struct Timing {
  int repeats;
  double min_seconds;
};

// Short kernels: 5 repeats of at least 0.3 s each; multi-second training steps: 3 single
// calls. --quick: one call of each.
Timing timing(const PipelineBenchOptions& o, bool heavy) {
  if (o.quick) return {1, 0.0};
  return heavy ? Timing{3, 0.0} : Timing{5, 0.3};
}

// The step of a Block Stacking demonstration where the gripper is about to grasp the first
// cube (the scene of the observation benchmarks in bench/buffer_bench.cc).
const Episode& demonstration() {
  static const Episode episode = [] {
    Environment env(make_task("block_stacking"));
    return expert_episode(env, 5);
  }();
  return episode;
}
constexpr std::size_t kStep = 8;

// Environment steps per second on one thread: expert action, physics, both cameras, fusion
// (resets excluded).
double env_steps_per_s(const PipelineBenchOptions& o) {
  Environment env(make_task("block_stacking"));
  const int steps = o.quick ? 10 : 400;
  std::vector<double> rates;
  std::uint64_t seed = 0;
  for (int r = 0; r < timing(o, false).repeats; ++r) {
    double seconds = 0.0;
    env.reset(seed++);
    std::unique_ptr<Expert> expert = env.task().make_expert();
    for (int i = 0; i < steps; ++i) {
      const auto start = std::chrono::steady_clock::now();
      const StepOutcome outcome = env.step(expert->act(env.sim()));
      const PointCloud cloud = fuse_frames(env.sim().capture());
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (cloud.size() == 0) throw std::runtime_error("bench: the cameras saw nothing");
      if (outcome.done) {
        env.reset(seed++);
        expert = env.task().make_expert();
      }
    }
    rates.push_back(steps / seconds);
  }
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

struct Shape {
  std::string key, method, protocol;
  int batch;              // 0: the protocol's
  std::string precision;  // "": the protocol's
};

torch::Device device_of(const PipelineBenchOptions& o) { return torch::Device(o.device); }

void synchronize(const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize();
}

TrainConfig config_of(const Shape& s, const PipelineBenchOptions& o) {
  TrainConfig c = make_train_config(s.method, s.protocol);
  if (s.batch > 0) c.batch_size = s.batch;
  if (o.quick) c.batch_size = 4;
  if (!s.precision.empty()) c.precision = parse_enum<nn::Precision>(s.precision, "precision");
  return c;
}

// The policy of `c`, freshly initialised from seed 0, on `device`.
std::shared_ptr<nn::PolicyImpl> fresh_policy(const TrainConfig& c, const torch::Device& device) {
  torch::manual_seed(0);
  auto policy = nn::make_policy(c.policy);
  policy->to(device);
  return policy;
}

double train_step_ms(const Shape& s, const PipelineBenchOptions& o) {
  const torch::Device device = device_of(o);
  const TrainConfig c = config_of(s, o);
  auto policy = fresh_policy(c, device);
  policy->train();
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
  const int n = c.policy.input_size;
  const torch::Tensor x = (torch::rand({c.batch_size, 2, n, n}) * 0.2).to(device);
  const torch::Tensor y = (torch::rand({c.batch_size, 5}) * 2 - 1).to(device);
  const Timing t = timing(o, true);
  return median_call_ms(
      [&] {
        nn::train_step(*policy, adam, x, y, c.precision);
        synchronize(device);
      },
      t.repeats, t.min_seconds);
}

// Batch-1 action in eval mode (cached filters), as the evaluator's PolicyRunner runs it.
double inference_ms(const Shape& s, const PipelineBenchOptions& o) {
  const torch::Device device = device_of(o);
  const TrainConfig c = config_of(s, o);
  auto policy = fresh_policy(c, device);
  policy->eval();
  const int n = c.policy.input_size;
  const torch::Tensor x = nn::to_input_layout((torch::rand({1, 2, n, n}) * 0.2).to(device), c.precision);
  const Timing t = timing(o, false);
  return median_call_ms(
      [&] {
        torch::NoGradGuard no_grad;
        const nn::PrecisionScope scope(c.precision, device);
        const torch::Tensor a = policy->act(x).to(torch::kCPU);
        if (a.size(1) != 5) throw std::runtime_error("bench: the policy did not return 5 action components");
      },
      t.repeats, t.min_seconds);
}

}  // namespace

nlohmann::json measure_pipeline(const PipelineBenchOptions& o) {
  torch::set_num_threads(o.threads);
  parse_enum<nn::Precision>(o.precision, "precision");
  nlohmann::json out = nlohmann::json::object();
  auto record = [&](nlohmann::json* where, const std::string& key, double value, const char* unit) {
    (*where)[key] = value;
    if (o.log) o.log(fmt::format("{:<28} {:10.3f} {}", key, value, unit));
  };
  const Timing fast = timing(o, false);

  record(&out, "env_steps_per_s", env_steps_per_s(o), "steps/s");

  const Episode& e = demonstration();
  const Observation& obs = e.observations[kStep];
  {
    Environment env(make_task("block_stacking"));
    env.reset(5);
    record(&out, "capture_ms", median_call_ms([&] { (void)env.sim().capture(); }, fast.repeats, fast.min_seconds),
           "ms");
  }
  record(&out, "observation_ms",
         median_call_ms([&] { (void)project(fuse_frames(obs.frames), obs.robot); }, fast.repeats, fast.min_seconds),
         "ms");
  const PointCloud cloud = fuse_frames(obs.frames);
  record(&out, "projection_ms",
         median_call_ms([&] { (void)project(cloud, obs.robot); }, fast.repeats, fast.min_seconds), "ms");

  // TS from the cached cloud: poses, validity checks, and the projection of every sample.
  auto ts_ms = [&](int breadth) {
    TransitionSimulationConfig tc;
    tc.breadth_n = breadth;
    const TransitionSimulator ts(tc, ActionLimits{}, Workspace{});
    Rng rng(1);
    return median_call_ms(
        [&] {
          SimulationCounts counts;
          for (const SampleSpec& spec : ts.simulate(e, kStep, cloud, rng, &counts)) {
            if (spec.origin != SampleOrigin::kExpert) (void)project(cloud, spec.robot);
          }
        },
        fast.repeats, fast.min_seconds);
  };
  record(&out, "simulated_observation_ms", ts_ms(1), "ms");
  record(&out, "ts_transition_ms", ts_ms(4), "ms");

  {
    const ObservationImage image = project(cloud, obs.robot);
    std::vector<float> rotated(image.depth_m.size());
    const NormalizedAction a{1.0f, 0.5f, -0.25f, 0.1f, 0.0f};
    record(&out, "augment_ms",
           median_call_ms(
               [&] {
                 rotate_image_into(image, 0.7, rotated.data());
                 (void)rotate_action(a, 0.7, OutOfBoxRule::kScale);
               },
               fast.repeats, fast.min_seconds),
           "ms");
  }
  {
    const TrainingBuffer buffer({e}, BufferConfig{}, ActionLimits{});
    Rng rng(2);
    Batch batch;
    record(&out, "batch_ms",
           median_call_ms([&] { buffer.fill_batch(&batch, 128, rng); }, fast.repeats, fast.min_seconds), "ms");
  }

  const std::vector<Shape> steps = {
      {"seil_paper_b128", "seil", "paper", 128, o.precision},
      {"seil_paper_b32", "seil", "paper", 32, o.precision},
      {"seil_cpu", "seil", "cpu", 0, ""},
      {"cnn_paper_b128", "cnn_bc", "paper", 128, o.precision},
      {"cnn_cpu", "cnn_bc", "cpu", 0, ""},
      {"implicit_cpu", "implicit_bc", "cpu", 0, ""},
  };
  out["train_step_ms"] = nlohmann::json::object();
  for (const Shape& s : steps) record(&out["train_step_ms"], s.key, train_step_ms(s, o), "ms");
  // The A/B of bf16: the same steps in fp32.
  out["train_step_ms_fp32"] = nlohmann::json::object();
  for (const Shape& s : {steps[0], steps[2]}) {
    Shape f = s;
    f.precision = "fp32";
    record(&out["train_step_ms_fp32"], s.key, train_step_ms(f, o), "ms");
  }

  const std::vector<Shape> policies = {
      {"seil_paper", "seil", "paper", 0, o.precision},
      {"seil_cpu", "seil", "cpu", 0, ""},
      {"cnn_paper", "cnn_bc", "paper", 0, o.precision},
  };
  out["inference_ms"] = nlohmann::json::object();
  out["inference_ms_fp32"] = nlohmann::json::object();
  for (const Shape& s : policies) record(&out["inference_ms"], s.key, inference_ms(s, o), "ms");
  for (Shape s : policies) {
    s.precision = "fp32";
    record(&out["inference_ms_fp32"], s.key, inference_ms(s, o), "ms");
  }

  out["threads"] = o.threads;
  out["device"] = o.device;
  out["precision"] = o.precision;
  out["quick"] = o.quick;
  out["libtorch"] = TORCH_VERSION;
  const CpuInfo cpu = read_cpu_info();
  out["cpu"] = describe(cpu);
  out["cpu_extensions"] = cpu.extensions;
  out["bf16_units"] = has_bf16_units(cpu);  // without them oneDNN emulates bf16 (docs/performance.md)
  return out;
}

}  // namespace seil
