#pragma once
// The paper's Table I (simulation success rates in %, each the mean of four runs, trained
// with the paper protocol), so an experiment's table can be read beside it. Jia et al.,
// "SEIL: Simulation-augmented Equivariant Imitation Learning" (ICRA 2023), Table I.
#include <optional>
#include <string>

namespace seil::experiment {

// The paper's success rate for `method` (seil, equi_bc, cnn_bc_ts, cnn_bc, implicit_bc) on
// `task` with `demos` demonstrations (1, 5, 10 or 100), in %; nullopt where the paper has none.
std::optional<double> paper_success_percent(const std::string& task, const std::string& method, int demos);

}  // namespace seil::experiment
