#include "seil/sensors/outlier_removal.h"

#include <algorithm>
#include <cmath>

#include "seil/sensors/neighbour_distances.h"

namespace seil::sensors {

OutlierRemovalStats remove_statistical_outliers(std::vector<Eigen::Vector3f>* points, int k, double std_ratio,
                                                int threads) {
  OutlierRemovalStats stats;
  const std::size_t n = points->size();
  if (k <= 0 || n <= static_cast<std::size_t>(k)) return stats;
  const std::vector<float> mean_distance = mean_neighbour_distances(*points, k, threads);

  double sum = 0.0, sum2 = 0.0;
  for (float d : mean_distance) {
    sum += d;
    sum2 += static_cast<double>(d) * d;
  }
  stats.mean_m = sum / n;
  // The sample standard deviation, as Open3D.
  stats.std_m = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1)));
  stats.threshold_m = stats.mean_m + std_ratio * stats.std_m;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (mean_distance[i] <= stats.threshold_m) (*points)[kept++] = (*points)[i];
  }
  stats.removed = n - kept;
  points->resize(kept);
  return stats;
}

}  // namespace seil::sensors
