// Observation projection, Transition Simulation, batch assembly and reading a demonstration's
// depth images (docs/performance.md).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "seil/augment/transition_simulation.h"
#include "seil/data/demo_file.h"
#include "seil/data/h5_handles.h"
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

// One camera's depth images of the benchmark's episode as a demonstration file stores them
// (shuffled, deflated, a chunk per step), read by HDF5's H5Dread (arg 0) and by seil's own
// chunk decoder (arg 1, data/h5_chunks.h, what the reader uses).
void BM_ReadDepthImages(benchmark::State& state) {
  const std::string path = (std::filesystem::temp_directory_path() / "seil_bench_read_depth.h5").string();
  data::DemoWriter writer(path, {{"env_name", "block_stacking"}, {"env_kwargs", nlohmann::json::object()}},
                          ActionLimits{});
  writer.add(demo());
  writer.finish();
  const data::h5::Node file = data::h5::open_file(path);  // open while its objects are (strong close)
  const data::h5::Node obs = data::h5::open_group(file, "data/demo_0/obs");
  const std::string name = demo().observations[0].frames[0].name + "_depth";
  const data::h5::Dataset depth(obs, name);
  std::size_t n = 1;
  for (hsize_t d : depth.shape()) n *= d;
  std::vector<std::uint16_t> out(n);
  for (auto _ : state) {
    if (state.range(0) == 0) {
      H5Dread(depth.id(), H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    } else {
      out = depth.read<std::uint16_t>();
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["images"] = static_cast<double>(depth.shape()[0]);
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadDepthImages)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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
