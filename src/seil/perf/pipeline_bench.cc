#include "seil/perf/pipeline_bench.h"

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <torch/cuda.h>
#include <torch/torch.h>
#include <torch/version.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <sstream>
#include <vector>

#include "seil/augment/rotation_augmentation.h"
#include "seil/augment/transition_simulation.h"
#include "seil/core/atomic_file.h"
#include "seil/core/cpu_info.h"
#include "seil/core/error.h"
#include "seil/data/training_buffer.h"
#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"
#include "seil/obs/projection.h"
#include "seil/perf/real_rig.h"
#include "seil/sensors/neighbour_distances.h"
#include "seil/sensors/outlier_removal.h"
#include "seil/sensors/sensor_fusion.h"
#include "seil/sensors/voxel_filter.h"
#include "seil/serve/policy_client.h"
#include "seil/serve/policy_server.h"
#include "seil/serve/policy_service.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/train/train_config.h"

namespace seil::perf {
namespace {

// A figure's repetitions, each calling for at least `min_seconds` after untimed warm-up calls
// (first-touch allocations, caches, lazily built kernels), or exactly `iterations` times.
struct Timing {
  int repetitions;
  double min_seconds;
  benchmark::IterationCount iterations = 0;  // > 0: instead of min_seconds, and no warm-up
};
// Shorter than a training step, so one call of it (as the short kernels' warm-up: 1 ms of
// calls).
constexpr double kOneCall = 1e-3;

// Short kernels: 5 repetitions of at least 0.3 s each; multi-second training steps: 3 single
// calls. --quick: 3 repetitions of 0.02 s for the short kernels (their median, so that one
// preempted stretch cannot reorder the figures whose work differs 2x or more) and one single
// training step.
Timing timing(const PipelineBenchOptions& o, bool heavy) {
  if (o.quick) return heavy ? Timing{1, kOneCall} : Timing{3, 0.02};
  return heavy ? Timing{3, kOneCall} : Timing{5, 0.3};
}

// Google Benchmark's runner over the figures, in the order added, timing wall time (the
// training steps and inference run on several threads, or on the GPU). Its JSON report gets
// every repetition and their statistics; the figure is their median (with one repetition,
// its time), in ms.
class Figures : public benchmark::BenchmarkReporter {
 public:
  Figures() = default;
  Figures(const Figures&) = delete;
  Figures& operator=(const Figures&) = delete;
  ~Figures() override { benchmark::ClearRegisteredBenchmarks(); }  // and the state each figure holds

  void add(const std::string& name, const Timing& t, std::function<void(benchmark::State&)> body) {
    benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name.c_str(), std::move(body));
    b->Repetitions(t.repetitions)->UseRealTime()->Unit(benchmark::kMillisecond);
    if (t.iterations > 0) {
      b->Iterations(t.iterations);
    } else {
      b->MinTime(t.min_seconds)->MinWarmUpTime(kOneCall);
    }
  }
  void add_calls(const std::string& name, const Timing& t, std::function<void()> call) {
    add(name, t, [call](benchmark::State& st) {
      for (auto _ : st) call();
    });
  }

  // Runs every figure: `done(name, ms)` as each is measured; the JSON report to `report`.
  void run(const std::string& report, std::function<void(const std::string&, double)> done) {
    std::ostringstream json;
    json_.SetOutputStream(&json);
    json_.SetErrorStream(&json);
    done_ = std::move(done);
    // Without benchmark::Initialize: every setting is the figure's own, and Google Benchmark
    // never reads seil's command line.
    benchmark::RunSpecifiedBenchmarks(this, "all");
    write_file_atomically(report, json.str());
  }

  bool ReportContext(const Context& context) override { return json_.ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    json_.ReportRuns(runs);
    for (const Run& r : runs) {
      const bool figure = r.run_type == Run::RT_Aggregate ? r.aggregate_name == "median" : r.repetitions == 1;
      if (figure) done_(r.run_name.function_name, 1e3 * r.GetAdjustedRealTime() / GetTimeUnitMultiplier(r.time_unit));
    }
  }
  void Finalize() override { json_.Finalize(); }

 private:
  benchmark::JSONReporter json_;
  std::function<void(const std::string&, double)> done_;
};

// The step of a Block Stacking demonstration where the gripper is about to grasp the first
// cube (the scene of the observation benchmarks in bench/buffer_bench.cc).
const Episode& demonstration() {
  static const Episode episode = [] {
    tasks::Environment env(tasks::make_task("block_stacking"));
    return tasks::expert_episode(env, 5);
  }();
  return episode;
}
constexpr std::size_t kStep = 8;

// One environment step on one thread: expert action, physics, both cameras, fusion; the
// resets at episode ends untimed. Each repetition starts an episode of the next seed.
void add_env_steps(Figures* figures, const PipelineBenchOptions& o) {
  auto env = std::make_shared<tasks::Environment>(tasks::make_task("block_stacking"));
  auto seed = std::make_shared<std::uint64_t>(0);
  figures->add("env_step_ms", {timing(o, false).repetitions, 0.0, o.quick ? 10 : 400},
               [env, seed](benchmark::State& st) {
                 env->reset((*seed)++);
                 std::unique_ptr<tasks::Expert> expert = env->task().make_expert();
                 for (auto _ : st) {
                   const tasks::StepOutcome outcome = env->step(expert->act(env->sim()));
                   if (fuse_frames(env->sim().capture()).size() == 0)
                     throw std::runtime_error("bench: the cameras saw nothing");
                   if (outcome.done) {
                     st.PauseTiming();
                     env->reset((*seed)++);
                     expert = env->task().make_expert();
                     st.ResumeTiming();
                   }
                 }
               });
}

// real_observation_ms: three cameras' depth images to the policy's image, and each stage alone on
// the points that stage sees inside the fusion (the crop and the robot removal applied first);
// and the same with no voxel filter (outlier removal over every point, as the reference) as the
// figure before that optimisation.
void add_real_observation(Figures* figures, const PipelineBenchOptions& o) {
  auto rig = std::make_shared<RealRig>(real_rig(0.002));
  const Timing fast = timing(o, false);
  figures->add_calls("real_observation_ms", fast,
                     [rig] { (void)obs::project(rig->fusion->fuse(rig->images, rig->robot_W), rig->robot_W); });
  const sensors::WorkspaceCalibration& w = rig->fusion->workspace();
  auto deprojected = std::make_shared<std::vector<Eigen::Vector3f>>();
  auto deproject = [rig, deprojected] {
    deprojected->clear();
    rig->fusion->select_points(rig->images, rig->robot_W, deprojected.get());
  };
  deproject();
  figures->add_calls("real_observation_stage_ms/deproject_crop", fast, [rig, deproject] { deproject(); });
  figures->add_calls("real_observation_stage_ms/voxels", fast, [w, deprojected] {
    std::vector<Eigen::Vector3f> points = *deprojected;
    sensors::voxel_downsample(&points, w.voxel_m);
  });
  auto voxels = std::make_shared<std::vector<Eigen::Vector3f>>(*deprojected);
  sensors::voxel_downsample(voxels.get(), w.voxel_m);
  figures->add_calls("real_observation_stage_ms/outliers", fast, [w, voxels] {
    std::vector<Eigen::Vector3f> points = *voxels;
    (void)sensors::remove_statistical_outliers(&points, w.outliers.neighbours, w.outliers.std_ratio);
  });
  // The same neighbours from a k-d tree (nanoflann), as before the grid search.
  figures->add_calls("real_observation_stage_ms/outliers_by_tree", timing(o, true), [w, voxels] {
    (void)sensors::mean_neighbour_distances_by_tree(*voxels, w.outliers.neighbours, 2);
  });
  auto cloud = std::make_shared<PointCloud>(rig->fusion->fuse(rig->images, rig->robot_W));
  figures->add_calls("real_observation_stage_ms/projection", fast,
                     [rig, cloud] { (void)obs::project(*cloud, rig->robot_W); });
  auto unvoxelled = std::make_shared<RealRig>(real_rig(0.0));
  figures->add_calls("real_observation_ms_unvoxelled", timing(o, true), [unvoxelled] {
    (void)obs::project(unvoxelled->fusion->fuse(unvoxelled->images, unvoxelled->robot_W), unvoxelled->robot_W);
  });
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

train::TrainConfig config_of(const Shape& s, const PipelineBenchOptions& o) {
  train::TrainConfig c = train::make_train_config(s.method, s.protocol);
  if (s.batch > 0) c.batch_size = s.batch;
  if (o.quick) c.batch_size = 4;
  if (!s.precision.empty()) c.precision = parse_enum<nn::Precision>(s.precision, "precision");
  return c;
}

// The policy of `c`, freshly initialised from seed 0, on `device`.
std::shared_ptr<nn::PolicyImpl> fresh_policy(const train::TrainConfig& c, const torch::Device& device) {
  torch::manual_seed(0);
  auto policy = nn::make_policy(c.policy);
  policy->to(device);
  return policy;
}

// One training step of `s`: forward, loss, backward, Adam.
std::function<void()> train_step(const Shape& s, const PipelineBenchOptions& o) {
  const torch::Device device = device_of(o);
  const train::TrainConfig c = config_of(s, o);
  auto policy = fresh_policy(c, device);
  policy->train();
  auto adam = std::make_shared<torch::optim::Adam>(policy->parameters(),
                                                   torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
  const int n = c.policy.input_size;
  const torch::Tensor x = (torch::rand({c.batch_size, 2, n, n}) * 0.2).to(device);
  const torch::Tensor y = (torch::rand({c.batch_size, 5}) * 2 - 1).to(device);
  return [=] {
    nn::train_step(*policy, *adam, x, y, c.precision);
    synchronize(device);
  };
}

// Batch-1 action in eval mode (cached filters), as the evaluator's PolicyRunner runs it.
std::function<void()> inference(const Shape& s, const PipelineBenchOptions& o) {
  const torch::Device device = device_of(o);
  const train::TrainConfig c = config_of(s, o);
  auto policy = fresh_policy(c, device);
  policy->eval();
  const int n = c.policy.input_size;
  const torch::Tensor x = nn::to_input_layout((torch::rand({1, 2, n, n}) * 0.2).to(device), c.precision);
  return [=] {
    torch::NoGradGuard no_grad;
    const nn::PrecisionScope scope(c.precision, device);
    const torch::Tensor a = policy->act(x).to(torch::kCPU);
    if (a.size(1) != 5) throw std::runtime_error("bench: the policy did not return 5 action components");
  };
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// serve_roundtrip_ms: a client's request of three 640 x 480 depth images (the real rig's) and the
// gripper state over loopback to `seil serve`'s server, fusion, projection and network included,
// until the action is back; percentiles over single requests, with the server's own account of
// its fusion and policy time.
nlohmann::json serve_roundtrip(const Shape& s, const PipelineBenchOptions& o, const RealRig& rig) {
  train::LoadedCheckpoint checkpoint;
  checkpoint.meta.config = config_of(s, o);
  checkpoint.meta.task = "block_stacking";
  checkpoint.policy = fresh_policy(checkpoint.meta.config, device_of(o));
  const serve::PolicyService service(
      std::move(checkpoint), sensors::SensorFusion(rig.fusion->cameras(), rig.fusion->workspace()), device_of(o));
  serve::ServerOptions server_options;
  server_options.port = 0;
  serve::PolicyServer server(service, server_options);
  server.start();
  serve::PolicyClient client("ws://127.0.0.1:" + std::to_string(server.port()));
  serve::Request request;
  request.robot = rig.robot_W;  // in the base frame, as a robot reports it
  const Eigen::Vector3d p_B = rig.fusion->X_WB().inverse() * rig.robot_W.pose.position();
  request.robot.pose.x = p_B.x();
  request.robot.pose.y = p_B.y();
  request.robot.pose.z = p_B.z();
  for (std::size_t c = 0; c < rig.images.size(); ++c)
    request.depth.emplace_back(rig.fusion->cameras().cameras[c].name, rig.images[c]);
  const int n = o.quick ? 3 : 100;
  std::vector<double> total, fusion, policy;
  for (int i = -2; i < n; ++i) {  // two warm-up requests
    const auto t0 = std::chrono::steady_clock::now();
    const serve::Reply r = client.infer(request);  // encoding included, as a robot's client pays it
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (i < 0) continue;
    total.push_back(ms);
    fusion.push_back(r.timing.fusion_ms);
    policy.push_back(r.timing.policy_ms);
  }
  server.stop();
  std::vector<double> rest(total.size());  // everything but fusion, request by request
  for (std::size_t i = 0; i < total.size(); ++i) rest[i] = total[i] - fusion[i];
  return {{"p50", percentile(total, 0.5)},
          {"p95", percentile(total, 0.95)},
          {"p99", percentile(total, 0.99)},
          {"requests", n},
          {"server_fusion_ms_p50", percentile(fusion, 0.5)},
          {"server_policy_ms_p50", percentile(policy, 0.5)},
          {"without_fusion",
           {{"p50", percentile(rest, 0.5)}, {"p95", percentile(rest, 0.95)}, {"p99", percentile(rest, 0.99)}}}};
}

}  // namespace

nlohmann::json measure_pipeline(const PipelineBenchOptions& o) {
  torch::set_num_threads(o.threads);
  parse_enum<nn::Precision>(o.precision, "precision");
  Figures figures;
  const Timing fast = timing(o, false);

  add_env_steps(&figures, o);

  const Episode& e = demonstration();
  const Observation& obs = e.observations[kStep];
  tasks::Environment camera_env(tasks::make_task("block_stacking"));
  camera_env.reset(5);
  figures.add_calls("capture_ms", fast, [&] { (void)camera_env.sim().capture(); });
  figures.add_calls("observation_ms", fast, [&] { (void)obs::project(fuse_frames(obs.frames), obs.robot); });
  const PointCloud cloud = fuse_frames(obs.frames);
  figures.add_calls("projection_ms", fast, [&] { (void)obs::project(cloud, obs.robot); });
  add_real_observation(&figures, o);

  // TS from the cached cloud: poses, validity checks, and the projection of every sample.
  auto ts_call = [&](int breadth) {
    augment::TransitionSimulationConfig tc;
    tc.breadth_n = breadth;
    auto ts = std::make_shared<const augment::TransitionSimulator>(tc, ActionLimits{}, Workspace{});
    auto rng = std::make_shared<Rng>(1);
    return [&, ts, rng] {
      augment::SimulationCounts counts;
      for (const augment::SampleSpec& spec : ts->simulate(e, kStep, cloud, *rng, &counts)) {
        if (spec.origin != augment::SampleOrigin::kExpert) (void)obs::project(cloud, spec.robot);
      }
    };
  };
  figures.add_calls("simulated_observation_ms", fast, ts_call(1));
  figures.add_calls("ts_transition_ms", fast, ts_call(4));

  const ObservationImage image = obs::project(cloud, obs.robot);
  std::vector<float> rotated(image.depth_m.size());
  figures.add_calls("augment_ms", fast, [&] {
    augment::rotate_image_into(image, 0.7, rotated.data());
    (void)augment::rotate_action(NormalizedAction{1.0f, 0.5f, -0.25f, 0.1f, 0.0f}, 0.7, augment::OutOfBoxRule::kScale);
  });
  const data::TrainingBuffer buffer({e}, data::BufferConfig{}, ActionLimits{});
  Rng batch_rng(2);
  data::Batch batch;
  figures.add_calls("batch_ms", fast, [&] { buffer.fill_batch(&batch, 128, batch_rng); });

  const std::vector<Shape> steps = {
      {"seil_paper_b128", "seil", "paper", 128, o.precision},
      {"seil_paper_b32", "seil", "paper", 32, o.precision},
      {"seil_cpu", "seil", "cpu", 0, ""},
      {"cnn_paper_b128", "cnn_bc", "paper", 128, o.precision},
      {"cnn_cpu", "cnn_bc", "cpu", 0, ""},
      {"implicit_cpu", "implicit_bc", "cpu", 0, ""},
  };
  for (const Shape& s : steps) figures.add_calls("train_step_ms/" + s.key, timing(o, true), train_step(s, o));
  // The A/B of bf16: the same steps in fp32.
  for (Shape s : {steps[0], steps[2]}) {
    s.precision = "fp32";
    figures.add_calls("train_step_ms_fp32/" + s.key, timing(o, true), train_step(s, o));
  }
  const std::vector<Shape> policies = {
      {"seil_paper", "seil", "paper", 0, o.precision},
      {"seil_cpu", "seil", "cpu", 0, ""},
      {"cnn_paper", "cnn_bc", "paper", 0, o.precision},
  };
  for (const Shape& s : policies) figures.add_calls("inference_ms/" + s.key, fast, inference(s, o));
  for (Shape s : policies) {
    s.precision = "fp32";
    figures.add_calls("inference_ms_fp32/" + s.key, fast, inference(s, o));
  }

  nlohmann::json out = nlohmann::json::object();
  auto record = [&](const std::string& name, double value, const char* unit) {
    out[nlohmann::json::json_pointer("/" + name)] = value;
    if (o.log) o.log(fmt::format("{:<34} {:10.3f} {}", name, value, unit));
  };
  figures.run(o.report, [&](const std::string& name, double ms) {
    if (name == "env_step_ms") return record("env_steps_per_s", 1000.0 / ms, "steps/s");
    record(name, ms, "ms");
  });

  {
    const RealRig rig = real_rig(0.002);
    for (const Shape& s :
         {Shape{"seil_cpu", "seil", "cpu", 0, ""}, Shape{"seil_paper", "seil", "paper", 0, o.precision}}) {
      const nlohmann::json r = serve_roundtrip(s, o, rig);
      out["serve_roundtrip_ms"][s.key] = r;
      if (o.log) {
        o.log(
            fmt::format("{:<34} {:10.3f} ms (p95 {:.3f}, p99 {:.3f}; server fusion {:.3f}, policy {:.3f}; without "
                        "fusion p99 {:.3f})",
                        "serve_roundtrip_ms/" + s.key + "/p50", r["p50"].get<double>(), r["p95"].get<double>(),
                        r["p99"].get<double>(), r["server_fusion_ms_p50"].get<double>(),
                        r["server_policy_ms_p50"].get<double>(), r["without_fusion"]["p99"].get<double>()));
      }
    }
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

std::vector<std::string> inconsistent_figures(const nlohmann::json& s) {
  struct Relation {
    const char *more, *less, *why;
    bool full_sizes_only;  // --quick trains at batch 4 throughout
  };
  const Relation relations[] = {
      {"/batch_ms", "/augment_ms", "a batch of 128 samples, each rotated, against one sample", false},
      {"/ts_transition_ms", "/simulated_observation_ms", "TS with n = 4 against n = 1", false},
      {"/observation_ms", "/projection_ms", "fusion and projection against the projection alone", false},
      {"/real_observation_ms", "/real_observation_stage_ms/projection",
       "real fusion and projection against the projection", false},
      {"/train_step_ms/seil_paper_b128", "/train_step_ms/seil_paper_b32", "batch 128 against 32", true},
  };
  std::vector<std::string> out;
  for (const Relation& r : relations) {
    if (r.full_sizes_only && s.value("quick", false)) continue;
    const double more = s.at(nlohmann::json::json_pointer(r.more)).get<double>();
    const double less = s.at(nlohmann::json::json_pointer(r.less)).get<double>();
    if (!(more > less)) {
      out.push_back(fmt::format("{} ({:.3f}) is not above {} ({:.3f}): {}", r.more + 1, more, r.less + 1, less, r.why));
    }
  }
  return out;
}

}  // namespace seil::perf
