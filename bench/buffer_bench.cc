// Observation projection, Transition Simulation and batch assembly (docs/performance.md).
#include <benchmark/benchmark.h>

#include "seil/augment/transition_simulation.h"
#include "seil/data/training_buffer.h"
#include "seil/obs/projection.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"

namespace seil {
namespace {

const Episode& demo() {
  static const Episode episode = [] {
    tasks::Environment env(tasks::make_task("block_stacking"));
    return tasks::expert_episode(env, 5);
  }();
  return episode;
}

// Pi of the default two-camera cloud (256 x 256 each) at a step near the cube.
void BM_Projection(benchmark::State& state) {
  const Observation& o = demo().observations[8];
  const PointCloud cloud = fuse_frames(o.frames);
  for (auto _ : state) benchmark::DoNotOptimize(obs::project(cloud, o.robot).depth_m.data());
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_Projection)->Unit(benchmark::kMillisecond);

// TS for one real transition with n = 4: the poses, validity checks and the four projections.
void BM_TransitionSimulationStep(benchmark::State& state) {
  const Episode& e = demo();
  const std::size_t t = 8;
  const auto cloud = std::make_shared<const PointCloud>(fuse_frames(e.observations[t].frames));
  const augment::TransitionSimulator ts(augment::TransitionSimulationConfig{}, ActionLimits{}, Workspace{});
  Rng rng(1);
  if (!ts.eligible(e, t)) state.SkipWithError("the benchmark's step is not simulated (a pause)");
  for (auto _ : state) {
    augment::SimulationCounts counts;
    const augment::SimulatedStep step = ts.simulate_with_clouds(e, t, cloud, rng, &counts);
    for (std::size_t i = 0; i < step.specs.size(); ++i) {
      if (step.specs[i].origin != augment::SampleOrigin::kExpert)
        benchmark::DoNotOptimize(obs::project(*step.clouds[i], step.specs[i].robot).depth_m.data());
    }
  }
}
BENCHMARK(BM_TransitionSimulationStep)->Unit(benchmark::kMillisecond);

const data::TrainingBuffer& buffer(bool reproject) {
  static const auto make = [](bool r) {
    data::BufferConfig c;
    c.rotation.reproject = r;
    return data::TrainingBuffer({demo()}, c, ActionLimits{});
  };
  static const data::TrainingBuffer resampled = make(false);
  static const data::TrainingBuffer reprojected = make(true);
  return reproject ? reprojected : resampled;
}

// A batch of 128 with rotation augmentation by image resampling (argument 0, the
// default) or by rotating the cloud and re-projecting (argument 1).
void BM_Batch128(benchmark::State& state) {
  const data::TrainingBuffer& b = buffer(state.range(0) == 1);
  Rng rng(2);
  data::Batch batch;
  for (auto _ : state) {
    b.fill_batch(&batch, 128, rng);
    benchmark::DoNotOptimize(batch.images.data());
  }
}
BENCHMARK(BM_Batch128)->Arg(0)->Arg(1)->ArgName("reproject")->Unit(benchmark::kMillisecond);

// The buffer of 10 Block Stacking demonstrations with TS (n = 4) and K = 64 angles: the
// build time, and the memory it holds (counter `bytes`).
void BM_BuildBuffer10Demos(benchmark::State& state) {
  std::vector<Episode> demos;
  tasks::Environment env(tasks::make_task("block_stacking"));
  for (int k = 0; k < 10; ++k) demos.push_back(tasks::expert_episode(env, derive_seed(0, k)));
  std::size_t bytes = 0, samples = 0;
  for (auto _ : state) {
    const data::TrainingBuffer b(demos, data::BufferConfig{}, ActionLimits{});
    bytes = b.memory_bytes();
    samples = b.size();
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_BuildBuffer10Demos)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace seil
