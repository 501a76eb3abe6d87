// The real cameras' fusion on the bench rig (perf/real_rig.h), CPU time per call: the neighbour
// search of the outlier filter by the grid and by a k-d tree, and the whole observation
// (docs/performance.md records the figures). CPU time, not wall time, so that a shared machine's
// load does not enter the comparison.
#include <benchmark/benchmark.h>

#include "seil/obs/projection.h"
#include "seil/perf/real_rig.h"
#include "seil/sensors/neighbour_distances.h"
#include "seil/sensors/voxel_filter.h"

namespace seil {
namespace {

// The points the outlier filter sees: deprojected, cropped, robot removed, voxelled.
const std::vector<Eigen::Vector3f>& filter_input() {
  static const std::vector<Eigen::Vector3f> points = [] {
    const perf::RealRig rig = perf::real_rig(0.002);
    std::vector<Eigen::Vector3f> out;
    rig.fusion->select_points(rig.images, rig.robot_W, &out);
    sensors::voxel_downsample(&out, rig.fusion->workspace().voxel_m);
    return out;
  }();
  return points;
}

// On 1 and 2 threads; wall time, as the fusion sees it.
void BM_NeighboursByGrid(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(sensors::mean_neighbour_distances(filter_input(), 50, threads).data());
  state.counters["points"] = static_cast<double>(filter_input().size());
}
BENCHMARK(BM_NeighboursByGrid)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_NeighboursByTree(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(sensors::mean_neighbour_distances_by_tree(filter_input(), 50, 1).data());
}
BENCHMARK(BM_NeighboursByTree)->Unit(benchmark::kMillisecond);

// Everything, as `real_observation_ms`, on the filter's default two threads (CPU time of both),
// with the wall time of each stage of the fusion (FusionTimings) as counters, in ms per call.
void BM_RealObservation(benchmark::State& state) {
  const perf::RealRig rig = perf::real_rig(0.002);
  sensors::FusionTimings sum, t;
  for (auto _ : state) {
    benchmark::DoNotOptimize(obs::project(rig.fusion->fuse(rig.images, rig.robot_W, &t), rig.robot_W));
    sum.deproject_ms += t.deproject_ms;
    sum.voxel_ms += t.voxel_ms;
    sum.outliers_ms += t.outliers_ms;
    sum.floor_ms += t.floor_ms;
  }
  const double calls = static_cast<double>(state.iterations());
  state.counters["deproject_ms"] = sum.deproject_ms / calls;
  state.counters["voxel_ms"] = sum.voxel_ms / calls;
  state.counters["outliers_ms"] = sum.outliers_ms / calls;
  state.counters["floor_ms"] = sum.floor_ms / calls;
}
BENCHMARK(BM_RealObservation)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace seil
