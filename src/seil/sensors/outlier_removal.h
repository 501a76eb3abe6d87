#pragma once
// Statistical outlier removal as Open3D's remove_statistical_outlier (the reference's filter):
// each point's mean distance to its k nearest neighbours; points whose mean exceeds the
// cloud's average of those means by more than std_ratio standard deviations are dropped. The
// neighbours come from neighbour_distances.h (a grid, and a k-d tree where the grid cannot
// answer).
#include <Eigen/Core>
#include <vector>

namespace seil::sensors {

struct OutlierRemovalStats {
  double mean_m = 0.0, std_m = 0.0;  // of the per-point mean neighbour distances
  double threshold_m = 0.0;
  std::size_t removed = 0;
};

// Filters `points` in place (order kept). k neighbours besides the point itself; k = 0, or a
// cloud of at most k points, is left as it is. Queries run on `threads` threads.
OutlierRemovalStats remove_statistical_outliers(std::vector<Eigen::Vector3f>* points, int k, double std_ratio,
                                                int threads = 2);

}  // namespace seil::sensors
