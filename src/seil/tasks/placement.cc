#include "seil/tasks/placement.h"

#include "seil/core/error.h"

namespace seil::tasks {

std::vector<Eigen::Vector2d> sample_positions(Rng& rng, const Workspace& workspace, const std::vector<double>& paddings,
                                              double min_distance) {
  return sample_positions(rng, workspace, paddings, [min_distance](int, int) { return min_distance; });
}

std::vector<Eigen::Vector2d> sample_positions(Rng& rng, const Workspace& workspace, const std::vector<double>& paddings,
                                              const std::function<double(int i, int j)>& min_distance) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    std::vector<Eigen::Vector2d> positions;
    bool ok = true;
    for (double padding : paddings) {
      const Eigen::Vector2d p(rng.uniform(workspace.lo.x() + padding / 2, workspace.hi.x() - padding / 2),
                              rng.uniform(workspace.lo.y() + padding / 2, workspace.hi.y() - padding / 2));
      const int j = static_cast<int>(positions.size());
      for (int i = 0; i < j; ++i) ok = ok && (p - positions[i]).norm() >= min_distance(i, j);
      positions.push_back(p);
    }
    if (ok) return positions;
  }
  throw Error("placement: no initial state found with the requested paddings and distances");
}

}  // namespace seil::tasks
