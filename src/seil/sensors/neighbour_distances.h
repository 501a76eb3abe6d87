#pragma once
// Each point's mean distance to its k nearest neighbours, exactly, for the statistical outlier
// filter. A uniform grid serves surface clouds (what depth cameras see): points are visited cell
// by cell, each cell's candidates (its 3 x 3 x 3 block) gathered once for all its points, and a
// point's answer is kept only where its k-th neighbour lies nearer than the block's boundary, so
// that no point outside could be nearer. The rest (sparse regions, flying pixels) search growing
// rings of cells around themselves until that holds. docs/performance.md has the measured gain
// over a k-d tree (nanoflann), which the tests use as the reference answer.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace seil::sensors {

struct NeighbourSearchStats {
  std::size_t from_block = 0;  // points answered from their cell's 3 x 3 x 3 block
  std::size_t alone = 0;       // points that searched wider rings of cells
};

// mean[i] = the mean of the distances from point i to its k nearest other points (a duplicate
// of point i counts as a neighbour at distance 0). Needs k < points.size().
std::vector<float> mean_neighbour_distances(const std::vector<Eigen::Vector3f>& points, int k, int threads,
                                            NeighbourSearchStats* stats = nullptr);

// The same from a k-d tree (nanoflann): the reference answer the grid is tested against.
std::vector<float> mean_neighbour_distances_by_tree(const std::vector<Eigen::Vector3f>& points, int k, int threads);

}  // namespace seil::sensors
