#pragma once
// The experiment's figures, drawn by matplotlib (scripts/plot_experiment.py) from the CSV files
// the experiment writes: per task, success against the number of demonstrations (one line per
// variant, standard-error bars); per task and demonstration count, success against training
// step (the paper's convergence figure).
#include <string>
#include <vector>

namespace seil::experiment {

struct PlotOutcome {
  std::vector<std::string> written;  // the PNGs under DIR/plots, sorted
  std::string error;                 // why there are none ("" when the script succeeded)
};

// Runs the plot script on experiment folder `dir` (which holds cells.csv and curves.csv),
// logging to DIR/plots/plot.log. The script is SEIL_PLOT_SCRIPT from the environment if set,
// else the source tree's; it runs under /usr/bin/python3, the Python of Debian's matplotlib.
PlotOutcome draw_experiment_plots(const std::string& dir);

}  // namespace seil::experiment
