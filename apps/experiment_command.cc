#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/experiment/experiment_run.h"

namespace seil::app {

void add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<experiment::ExperimentOptions>();
  auto backend = std::make_shared<std::string>("local");
  auto status = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("experiment", "a grid of training runs, resumable; table, CSV and plots");
  cmd->add_option("--grid", o->grid, "grid file (JSON; README: Grid files)")->required();
  cmd->add_option("--out", o->out, "experiment folder")->required();
  cmd->add_option("--parallel", o->parallel, "runs at once (default: the grid's, else 1)")->check(at_least(1));
  cmd->add_option("--limit", o->limit, "start at most N runs now (the rest stay pending)")->check(at_least(1));
  cmd->add_option("--reuse", o->reuse,
                  "another experiment folder: its finished runs with the same task, demonstrations and settings "
                  "are copied, not trained again (repeatable)");
  cmd->add_flag("--aggregate-only", o->aggregate_only, "only rebuild results.csv, table.md and the plots");
  cmd->add_option("--backend", *backend, "local (a process pool here) or slurm (job arrays)")->capture_default_str();
  cmd->add_option("--slurm-args", o->slurm_args,
                  "more sbatch flags for every job, e.g. \"--partition=gpu --time=2:00:00\"");
  cmd->add_flag("--wait", o->wait, "slurm: follow the jobs to the end, then aggregate here");
  cmd->add_flag("--status", *status, "print each run's state (its folder's, and Slurm's queue's); changes nothing");
  cmd->callback([o, backend, status] {
    o->backend = parse_enum<experiment::Backend>(*backend, "--backend");
    if (*status) {
      experiment::experiment_status(*o);
    } else {
      experiment::run_experiment(*o);
    }
  });
}

}  // namespace seil::app
