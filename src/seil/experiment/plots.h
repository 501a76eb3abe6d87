#pragma once
// The experiment's figures: per task, success against the number of demonstrations (one
// line per method, standard-error bars); per task and demonstration count, success against
// training step (the paper's convergence figure).
#include <string>
#include <vector>

#include "seil/experiment/results.h"

namespace seil {

// Writes the PNGs under `dir` (created); returns their paths.
std::vector<std::string> write_experiment_plots(const Grid& grid, const std::vector<CellSummary>& cells,
                                                const std::vector<Curve>& curves, const std::string& dir);

}  // namespace seil
