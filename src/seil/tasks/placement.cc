#include "seil/tasks/placement.h"

#include "seil/core/error.h"

namespace seil {

std::vector<Eigen::Vector2d> sample_positions(Rng& rng, const Workspace& workspace, const std::vector<double>& paddings,
                                              double min_distance) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    std::vector<Eigen::Vector2d> positions;
    bool ok = true;
    for (double padding : paddings) {
      const Eigen::Vector2d p(rng.uniform(workspace.lo.x() + padding / 2, workspace.hi.x() - padding / 2),
                              rng.uniform(workspace.lo.y() + padding / 2, workspace.hi.y() - padding / 2));
      for (const auto& q : positions) ok = ok && (p - q).norm() >= min_distance;
      positions.push_back(p);
    }
    if (ok) return positions;
  }
  throw Error("placement: no initial state found with the requested paddings and distances");
}

}  // namespace seil
