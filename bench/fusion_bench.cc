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

void BM_NeighboursByGrid(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(sensors::mean_neighbour_distances(filter_input(), 50, 1).data());
  state.counters["points"] = static_cast<double>(filter_input().size());
}
BENCHMARK(BM_NeighboursByGrid)->Unit(benchmark::kMillisecond);

void BM_NeighboursByTree(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(sensors::mean_neighbour_distances_by_tree(filter_input(), 50, 1).data());
}
BENCHMARK(BM_NeighboursByTree)->Unit(benchmark::kMillisecond);

// Everything, as `real_observation_ms`, on the filter's default two threads (CPU time of both).
void BM_RealObservation(benchmark::State& state) {
  const perf::RealRig rig = perf::real_rig(0.002);
  for (auto _ : state) benchmark::DoNotOptimize(obs::project(rig.fusion->fuse(rig.images, rig.robot_W), rig.robot_W));
}
BENCHMARK(BM_RealObservation)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace seil
