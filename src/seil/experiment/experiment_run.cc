#include "seil/experiment/experiment_run.h"

#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/experiment/child_process.h"
#include "seil/experiment/job_pool.h"
#include "seil/experiment/plots.h"
#include "seil/experiment/results.h"

namespace seil {
namespace {

bool has_demos(const std::string& path, int episodes) {
  if (!std::filesystem::exists(path)) return false;
  try {
    return read_demo_header(path).num_demos >= episodes;
  } catch (const Error&) {
    return false;  // damaged: collect again (the writer replaces it atomically)
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Another experiment folder whose finished runs this grid may copy.
struct ReuseSource {
  std::string dir;
  Grid grid;
  std::vector<RunResult> results;
};

ReuseSource read_reuse_source(const std::string& dir) {
  const std::string grid_file = dir + "/grid.json";
  if (!std::filesystem::exists(grid_file)) {
    throw Error("--reuse " + dir + ": not an experiment folder (it has no grid.json)");
  }
  Grid grid = read_grid(grid_file);
  std::vector<RunResult> results = read_results(grid, dir);
  return {dir, std::move(grid), std::move(results)};
}

// The seeds of the first `count` demonstrations of `path`, in order (its header holds them).
std::vector<std::uint64_t> demo_seeds(const std::string& path, int count) {
  std::vector<std::uint64_t> seeds = read_demo_header(path).seeds;
  seeds.resize(std::min<std::size_t>(seeds.size(), static_cast<std::size_t>(count)));
  return seeds;
}

// Copies a finished run's folder (the text files and whatever checkpoints it kept) over
// `dir`, which is emptied first so no half-run of this grid is left mixed with it.
void copy_run(const std::string& from, const std::string& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* name : {"config.json", "run_config.json", "metrics.jsonl", "train.log", "best.ckpt", "last.ckpt",
                           "summary.json"}) {  // summary.json last: it marks the run done
    const std::string source = from + "/" + name;
    if (std::filesystem::exists(source)) std::filesystem::copy_file(source, dir + "/" + name);
  }
  write_json(dir + "/reused.json", {{"from", from}});
}

}  // namespace

nlohmann::json run_experiment(const ExperimentOptions& o) {
  const Grid grid = read_grid(o.grid);  // every run's settings are checked before anything runs
  std::vector<ReuseSource> sources;
  for (const std::string& dir : o.reuse) sources.push_back(read_reuse_source(dir));
  const OutDirLock lock = lock_out_dir(o.out, "seil experiment");
  const Stopwatch clock;
  const int parallel = std::max(1, o.parallel > 0 ? o.parallel : grid.parallel);
  cpu_set_t allowed;
  const int cores = sched_getaffinity(0, sizeof(allowed), &allowed) == 0
                        ? std::max(1, CPU_COUNT(&allowed))
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = grid.threads_per_run > 0 ? grid.threads_per_run : std::max(1, cores / parallel);
  // A run folder made with other settings than the grid now gives it is an error before
  // anything is written: aggregating it under this grid's name would misreport it.
  // Collection never touches run folders, so this reading also tells which runs are done.
  const std::vector<RunResult> before = read_results(grid, o.out);
  for (std::size_t i = 0; i < grid.runs.size(); ++i) {
    if (!before[i].mismatch.empty()) {
      throw Error(o.out + "/" + grid.runs[i].dir + " was run with other settings than the grid now gives it (field '" +
                  before[i].mismatch.substr(1) + "'): remove that folder or use another --out");
    }
  }
  write_text_file(o.out + "/grid.json", read_text(o.grid));  // the grid beside its results
  std::vector<std::string> reuse_dirs;
  for (const ReuseSource& s : sources) reuse_dirs.push_back(s.dir);
  write_json(o.out + "/config.json", {{"command", "experiment"},
                                      {"grid", o.grid},
                                      {"out", o.out},
                                      {"parallel", parallel},
                                      {"threads_per_run", threads},
                                      {"limit", o.limit},
                                      {"reuse", reuse_dirs},
                                      {"aggregate_only", o.aggregate_only}});

  std::vector<std::string> failed;
  bool interrupted = false;
  int started = 0;
  if (!o.aggregate_only) {
    const std::string exe = self_executable();
    // Demonstrations first: every run of a (task, seed) shares them.
    std::deque<Job> collect;
    for (const GridData& d : grid.data) {
      const std::string dir = o.out + "/" + d.dir;
      if (has_demos(dir + "/demos.h5", d.episodes)) continue;
      prepare_out_dir(dir);
      collect.push_back({"collect " + d.dir,
                         {exe, "collect", "--task", d.task, "--episodes", std::to_string(d.episodes), "--seed",
                          std::to_string(d.seed), "--out", dir},
                         dir + "/collect.log"});
    }
    PoolOutcome c = run_pool(std::move(collect), parallel);
    failed = c.failed;
    interrupted = c.interrupted;

    std::deque<Job> train;
    int done = 0, reused = 0;
    for (std::size_t i = 0; i < grid.runs.size() && !interrupted; ++i) {
      const GridRun& run = grid.runs[i];
      if (before[i].status == RunStatus::kDone) {
        ++done;
        continue;
      }
      if (!has_demos(o.out + "/" + run.data, run.demos)) continue;  // its collection failed
      if (!sources.empty()) {
        const std::vector<std::uint64_t> seeds = demo_seeds(o.out + "/" + run.data, run.demos);
        bool copied = false;
        for (const ReuseSource& source : sources) {
          const int k = find_reusable_run(run, seeds, source.grid, source.results);
          if (k < 0) continue;
          const std::string from = source.dir + "/" + source.grid.runs[k].dir;
          copy_run(from, o.out + "/" + run.dir);
          spdlog::info("experiment: {} reused from {}", run.dir, from);
          copied = true;
          break;
        }
        if (copied) {
          ++reused;
          continue;
        }
      }
      if (o.limit > 0 && started >= o.limit) break;
      const std::string dir = o.out + "/" + run.dir;
      prepare_out_dir(dir);
      // A run without a checkpoint starts from step 0 (a fresh clone has none: they are not
      // committed), so an earlier attempt's log lines would describe a run that no longer exists.
      if (!std::filesystem::exists(dir + "/last.ckpt")) std::filesystem::remove(dir + "/train.log");
      TrainConfig config = run.config;
      config.threads = threads;
      write_json(dir + "/run_config.json", to_json(config));
      train.push_back(
          {run.dir,
           {exe, "train", "--data", o.out + "/" + run.data, "--method", run.variant.method, "--config",
            dir + "/run_config.json", "--out", dir, "--demos", std::to_string(run.demos), "--device", config.device},
           dir + "/train.log"});
      ++started;
    }
    spdlog::info(
        "experiment: {} runs in the grid, {} finished before, {} reused from other experiments, {} to run now "
        "({} at once, {} threads each)",
        grid.runs.size(), done, reused, train.size(), parallel, threads);
    PoolOutcome t = run_pool(std::move(train), parallel);
    failed.insert(failed.end(), t.failed.begin(), t.failed.end());
    interrupted = interrupted || t.interrupted;
  }

  // Aggregate whatever exists, finished or not.
  const std::vector<RunResult> results = read_results(grid, o.out);
  const std::vector<CellSummary> cells = summarise(results);
  const std::string table = results_table_markdown(grid, cells);
  const std::string paper = paper_table_markdown(grid, cells);
  write_text_file(o.out + "/results.csv", results_csv(results));
  write_text_file(o.out + "/table.md",
                  "Best success rate (%), mean ± standard error over seeds:\n\n" + table +
                      (paper.empty() ? ""
                                     : "\nThe paper's Table I for the same cells (paper protocol, mean of four "
                                       "runs; \"-\": not in the paper):\n\n" +
                                           paper));
  write_text_file(o.out + "/cells.csv", cells_csv(cells));
  write_text_file(o.out + "/curves.csv", curves_csv(convergence_curves(results)));
  const PlotOutcome plots = draw_experiment_plots(o.out);
  if (!plots.error.empty()) spdlog::warn("experiment: no plots: {}", plots.error);
  int finished = 0;
  for (const RunResult& r : results) finished += r.status == RunStatus::kDone;
  nlohmann::json summary = {{"runs", results.size()},     {"finished", finished},       {"failed", failed},
                            {"interrupted", interrupted}, {"seconds", clock.seconds()}, {"plots", plots.written}};
  if (!plots.error.empty()) summary["plot_error"] = plots.error;
  write_json(o.out + "/summary.json", summary);
  spdlog::info("experiment: {}/{} runs finished; best success rate (%), mean ± standard error over seeds:\n{}",
               finished, results.size(), table);
  if (interrupted) {
    throw Error("experiment interrupted: " + std::to_string(finished) + "/" + std::to_string(results.size()) +
                " runs finished; run the same command again to resume");
  }
  if (!failed.empty()) {
    std::string list;
    for (const std::string& f : failed) list += "\n  " + f;
    throw Error(std::to_string(failed.size()) + " job(s) failed:" + list);
  }
  return summary;
}

}  // namespace seil
