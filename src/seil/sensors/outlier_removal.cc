#include "seil/sensors/outlier_removal.h"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <thread>

namespace seil {
namespace {

struct Cloud {
  const std::vector<Eigen::Vector3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, std::uint32_t>;

}  // namespace

OutlierRemovalStats remove_statistical_outliers(std::vector<Eigen::Vector3f>* points, int k, double std_ratio,
                                                int threads) {
  OutlierRemovalStats stats;
  const std::size_t n = points->size();
  if (k <= 0 || n <= static_cast<std::size_t>(k)) return stats;
  const Cloud cloud{*points};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();

  std::vector<float> mean_distance(n);
  auto query = [&](std::size_t begin, std::size_t end) {
    const std::size_t wanted = static_cast<std::size_t>(k) + 1;  // the point itself comes first
    std::vector<std::uint32_t> index(wanted);
    std::vector<float> d2(wanted);
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t found = tree.knnSearch((*points)[i].data(), wanted, index.data(), d2.data());
      double sum = 0.0;
      for (std::size_t j = 1; j < found; ++j) sum += std::sqrt(d2[j]);
      mean_distance[i] = static_cast<float>(sum / static_cast<double>(found - 1));
    }
  };
  const int workers = std::max(1, std::min<int>(threads, static_cast<int>(n / 4096) + 1));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(query, n * w / workers, n * (w + 1) / workers);
  query(0, n / workers);
  for (std::thread& t : pool) t.join();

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

}  // namespace seil
