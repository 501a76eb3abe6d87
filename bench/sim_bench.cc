// Simulation and sensing throughput (docs/performance.md records the figures).
#include <benchmark/benchmark.h>

#include "seil/core/camera_frame.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"

namespace seil {
namespace {

// One environment step as collection runs it: physics, both cameras, fusion.
void BM_EnvironmentStep(benchmark::State& state, const char* task) {
  tasks::Environment env(tasks::make_task(task));
  std::unique_ptr<tasks::Expert> expert;
  std::uint64_t seed = 0;
  auto restart = [&] {
    env.reset(seed++);
    expert = env.task().make_expert();
  };
  restart();
  for (auto _ : state) {
    const tasks::StepOutcome outcome = env.step(expert->act(env.sim()));
    const PointCloud cloud = fuse_frames(env.sim().capture());
    benchmark::DoNotOptimize(cloud.p_W.data());
    if (outcome.done) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
  }
}
BENCHMARK_CAPTURE(BM_EnvironmentStep, block_stacking, "block_stacking")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EnvironmentStep, block_in_bowl, "block_in_bowl")->Unit(benchmark::kMillisecond);

// The two cameras with the culled per-geom ray caster (what capture() does).
void BM_CaptureCulledRays(benchmark::State& state) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  env.reset(1);
  for (auto _ : state) benchmark::DoNotOptimize(env.sim().capture());
}
BENCHMARK(BM_CaptureCulledRays)->Unit(benchmark::kMillisecond);

// The same images with one mj_ray call per pixel: the alternative we measured against.
void BM_CaptureMjRayPerPixel(benchmark::State& state) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  env.reset(1);
  const mjModel* m = env.sim().model();
  const mjData* d = env.sim().data();
  std::vector<sim::DepthCamera> cameras;
  for (const auto& c : env.sim().config().rig.cameras) cameras.emplace_back(c);
  for (auto _ : state) {
    double sum = 0;
    for (const sim::DepthCamera& cam : cameras) {
      const CameraIntrinsics& K = cam.intrinsics();
      const Eigen::Matrix3d R_WC = cam.X_WC().linear();
      const mjtNum* eye = cam.X_WC().translation().data();
      for (int row = 0; row < K.height; ++row) {
        for (int col = 0; col < K.width; ++col) {
          const Eigen::Vector3d ray = R_WC * Eigen::Vector3d((col + 0.5 - K.cx) / K.fx, (row + 0.5 - K.cy) / K.fy, 1);
          int geom = -1;
          sum += mj_ray(m, d, eye, ray.data(), nullptr, 1, -1, &geom);
        }
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_CaptureMjRayPerPixel)->Unit(benchmark::kMillisecond);

void BM_FuseTwoCameras(benchmark::State& state) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  env.reset(1);
  const std::vector<CameraFrame> frames = env.sim().capture();
  for (auto _ : state) benchmark::DoNotOptimize(fuse_frames(frames).p_W.data());
}
BENCHMARK(BM_FuseTwoCameras)->Unit(benchmark::kMillisecond);

void BM_PhysicsStepOnly(benchmark::State& state) {
  tasks::Environment env(tasks::make_task("block_stacking"));
  std::unique_ptr<tasks::Expert> expert;
  std::uint64_t seed = 0;
  env.reset(seed);
  expert = env.task().make_expert();
  for (auto _ : state) {
    if (env.step(expert->act(env.sim())).done) {
      state.PauseTiming();
      env.reset(++seed);
      expert = env.task().make_expert();
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_PhysicsStepOnly)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace seil
