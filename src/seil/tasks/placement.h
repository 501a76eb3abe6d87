#pragma once
// Initial object positions as the reference draws them: uniform in the workspace shrunk
// by each object's padding / 2, every pair at least min_distance apart.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "seil/core/pose.h"
#include "seil/core/rng.h"

namespace seil::tasks {

// One xy position per padding; throws seil::Error if no placement is found in many tries.
std::vector<Eigen::Vector2d> sample_positions(Rng& rng, const Workspace& workspace, const std::vector<double>& paddings,
                                              double min_distance);
// The same with a distance of its own for each pair (i < j) of objects.
std::vector<Eigen::Vector2d> sample_positions(Rng& rng, const Workspace& workspace, const std::vector<double>& paddings,
                                              const std::function<double(int i, int j)>& min_distance);

}  // namespace seil::tasks
