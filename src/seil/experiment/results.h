#pragma once
// What an experiment grid's runs measured, read back from their folders, and the summaries
// the paper reports: per (task, variant, demonstrations), the mean over seeds of each run's
// best evaluation (the reference reports the maximum over a run's evaluations) with its
// standard error, a Table I style markdown table, the rows of results.csv, and the mean
// evaluation curve over training steps (the paper's convergence figure).
#include <cstdint>
#include <string>
#include <vector>

#include "seil/core/enum_names.h"
#include "seil/experiment/grid.h"
#include "seil/train/run_files.h"  // EvalPoint

namespace seil::experiment {

// A run folder's state: finished, with evaluations but unfinished, or nothing to show yet.
enum class RunStatus { kPending, kPartial, kDone };
// "pending", "partial", "done": results.csv's words.
const std::vector<EnumName<RunStatus>>& enum_names(RunStatus);

struct RunResult {
  std::string task, variant, method;
  int demos = 0;
  std::uint64_t seed = 0;
  RunStatus status = RunStatus::kPending;
  int steps_done = 0, steps = 0;
  std::vector<train::EvalPoint> evals;  // in step order
  double train_seconds = 0.0, eval_seconds = 0.0;
  std::string mismatch;  // the first setting in which the folder's run differs from the grid's ("" if none)
  std::vector<std::uint64_t> demo_seeds;  // of the demonstrations it trained on (a finished run's summary)

  // The first evaluation with the highest success rate ({-1, -1} when it has none).
  train::EvalPoint best_eval() const;
  double best_success_rate() const { return best_eval().success_rate; }
};

// Reads each run's summary.json (finished) or metrics.jsonl (partial) under `experiment_dir`,
// and compares the settings in its config.json with the grid's (RunResult::mismatch). A
// damaged file makes its run "pending" rather than stopping the aggregation.
std::vector<RunResult> read_results(const Grid& grid, const std::string& experiment_dir);

// The index of a finished run of another grid (`source`, its results `source_results`) that
// trained exactly what `run` would: the same task, the same demonstrations (`demo_seeds`, in
// order), the same settings and as many steps. -1 if there is none. Lets grids that share
// cells (Table I and the ablation share SEIL and CNN BC on Block in Bowl) train them once.
int find_reusable_run(const GridRun& run, const std::vector<std::uint64_t>& demo_seeds, const Grid& source,
                      const std::vector<RunResult>& source_results);

struct MeanSe {
  double mean = 0.0, se = 0.0;
  int n = 0;
};
// Mean and standard error (sample standard deviation / sqrt(n); 0 for a single value).
MeanSe mean_and_se(const std::vector<double>& values);

struct CellSummary {
  std::string task, variant;
  int demos = 0;
  MeanSe best;   // over the cell's runs with evaluations, of best_success_rate
  int runs = 0;  // runs in the grid for this cell
  int finished = 0;
};
// One cell per (task, variant, demos) of the grid, in the grid's order.
std::vector<CellSummary> summarise(const std::vector<RunResult>& results);

// Markdown: one row per variant, a column group per task with a column per demonstration
// count; cells "mean ± se" in percent over the runs with evaluations (an unfinished run
// counts with its best so far), with "(k/n done)" when only k of its n runs have finished.
std::string results_table_markdown(const Grid& grid, const std::vector<CellSummary>& cells);

// The paper's Table I figures for the same cells (the same layout), for every variant that
// is one of the paper's methods without settings of its own; "-" where the paper has no
// figure, "" if no variant is one of its methods.
std::string paper_table_markdown(const Grid& grid, const std::vector<CellSummary>& cells);

// results.csv: a header and one row per run.
std::string results_csv(const std::vector<RunResult>& results);

// The mean success rate over a cell's runs at each evaluation step that all of its runs
// with results have reached.
struct Curve {
  std::string task, variant;
  int demos = 0;
  std::vector<train::EvalPoint> points;
  std::vector<double> se;  // per point
};
std::vector<Curve> convergence_curves(const std::vector<RunResult>& results);

// cells.csv and curves.csv, what scripts/plot_experiment.py draws: one row per cell
// (task, variant, demos, runs, finished, n, best_mean, best_se), and one per point of each
// cell's curve (task, variant, demos, step, success_rate, se); rates as fractions.
std::string cells_csv(const std::vector<CellSummary>& cells);
std::string curves_csv(const std::vector<Curve>& curves);

}  // namespace seil::experiment
