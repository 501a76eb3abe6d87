#include "seil/experiment/experiment_run.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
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
#include "seil/experiment/slurm_backend.h"

namespace seil::experiment {
namespace {

bool has_demos(const std::string& path, int episodes) {
  if (!std::filesystem::exists(path)) return false;
  try {
    return data::read_demo_header(path).num_demos >= episodes;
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
  std::vector<std::uint64_t> seeds = data::read_demo_header(path).seeds;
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
  data::write_json(dir + "/reused.json", {{"from", from}});
}

// Demonstrations first: every run of a (task, seed) shares them. `skip`: labels already queued.
std::vector<Job> collection_jobs(const Grid& grid, const std::string& out, const std::string& exe,
                                 const std::map<std::string, std::string>& skip) {
  std::vector<Job> jobs;
  for (const GridData& d : grid.data) {
    const std::string dir = out + "/" + d.dir;
    const std::string label = "collect " + d.dir;
    if (has_demos(dir + "/demos.h5", d.episodes) || skip.count(label) > 0) continue;
    prepare_out_dir(dir);
    jobs.push_back({label,
                    {exe, "collect", "--task", d.task, "--episodes", std::to_string(d.episodes), "--seed",
                     std::to_string(d.seed), "--out", dir},
                    dir + "/collect.log"});
  }
  return jobs;
}

struct TrainingPlan {
  std::vector<Job> jobs;
  int done = 0, reused = 0, queued = 0;
};

// A job for every run not finished, not reused from another experiment and not already
// queued (`skip`). With `collected`, a run whose demonstrations are missing (their collection
// failed) is left out; without it (Slurm: the collection is still to come) it is planned.
TrainingPlan training_jobs(const Grid& grid, const ExperimentOptions& o, const std::vector<RunResult>& before,
                           const std::vector<ReuseSource>& sources, int threads, const std::string& exe, bool collected,
                           const std::map<std::string, std::string>& skip) {
  TrainingPlan plan;
  for (std::size_t i = 0; i < grid.runs.size(); ++i) {
    const GridRun& run = grid.runs[i];
    if (before[i].status == RunStatus::kDone) {
      ++plan.done;
      continue;
    }
    if (skip.count(run.dir) > 0) {
      ++plan.queued;
      continue;
    }
    const bool has_data = has_demos(o.out + "/" + run.data, run.demos);
    if (!has_data && collected) continue;  // its collection failed
    if (has_data && !sources.empty()) {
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
        ++plan.reused;
        continue;
      }
    }
    if (o.limit > 0 && static_cast<int>(plan.jobs.size()) >= o.limit) break;
    const std::string dir = o.out + "/" + run.dir;
    prepare_out_dir(dir);
    // A run without a checkpoint starts from step 0 (a fresh clone has none: they are not
    // committed), so an earlier attempt's log lines would describe a run that no longer exists.
    if (!std::filesystem::exists(dir + "/last.ckpt")) std::filesystem::remove(dir + "/train.log");
    train::TrainConfig config = run.config;
    config.threads = threads;
    data::write_json(dir + "/run_config.json", to_json(config));
    plan.jobs.push_back(
        {run.dir,
         {exe, "train", "--data", o.out + "/" + run.data, "--method", run.variant.method, "--config",
          dir + "/run_config.json", "--out", dir, "--demos", std::to_string(run.demos), "--device", config.device},
         dir + "/train.log"});
  }
  return plan;
}

std::deque<Job> to_deque(const std::vector<Job>& jobs) { return std::deque<Job>(jobs.begin(), jobs.end()); }

// Every job of one experiment folder carries this name in Slurm's queue.
std::string slurm_job_name(const std::string& out) {
  const std::string absolute = std::filesystem::absolute(out).lexically_normal().string();
  return "seil-" + std::to_string(std::hash<std::string>{}(absolute) % 1000000007u);
}

// Follows this experiment's Slurm jobs until none is queued or running.
void wait_for_slurm(const std::string& out, const std::string& job_name) {
  std::size_t last = 0;
  for (;;) {
    const std::map<std::string, std::string> active = active_slurm_jobs(out, job_name);
    if (active.empty()) return;
    if (active.size() != last) {
      int running = 0;
      for (const auto& [label, state] : active) running += state == "RUNNING";
      spdlog::info("experiment: {} Slurm jobs left ({} running)", active.size(), running);
      last = active.size();
    }
    if (interrupt_requested()) {
      throw Error("experiment: stopped waiting; the Slurm jobs go on (`seil experiment --status` follows them)");
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
}

}  // namespace

const std::vector<EnumName<Backend>>& enum_names(Backend) {
  static const std::vector<EnumName<Backend>> names = {{Backend::kLocal, "local"}, {Backend::kSlurm, "slurm"}};
  return names;
}

nlohmann::json run_experiment(const ExperimentOptions& o) {
  const Grid grid = read_grid(o.grid);  // every run's settings are checked before anything runs
  std::vector<ReuseSource> sources;
  for (const std::string& dir : o.reuse) sources.push_back(read_reuse_source(dir));
  const OutDirLock lock = lock_out_dir(o.out, "seil experiment");
  const Stopwatch clock;
  const bool slurm = o.backend == Backend::kSlurm;
  const int parallel = std::max(1, o.parallel > 0 ? o.parallel : grid.parallel);
  cpu_set_t allowed;
  const int cores = sched_getaffinity(0, sizeof(allowed), &allowed) == 0
                        ? std::max(1, CPU_COUNT(&allowed))
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // On Slurm each run gets its own allocation: the grid's threads_per_run, else one core.
  const int threads = grid.threads_per_run > 0 ? grid.threads_per_run : slurm ? 1 : std::max(1, cores / parallel);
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
  if (!o.aggregate_only) {
    // The grid and the invocation beside the results; aggregating alone keeps those of the
    // invocation that ran the grid.
    data::write_text_file(o.out + "/grid.json", read_text(o.grid));
    std::vector<std::string> reuse_dirs;
    for (const ReuseSource& s : sources) reuse_dirs.push_back(s.dir);
    data::write_json(o.out + "/config.json", {{"command", "experiment"},
                                              {"grid", o.grid},
                                              {"out", o.out},
                                              {"backend", name_of(o.backend)},
                                              {"parallel", parallel},
                                              {"threads_per_run", threads},
                                              {"limit", o.limit},
                                              {"reuse", reuse_dirs}});
  }

  std::vector<std::string> failed;
  bool interrupted = false;
  nlohmann::json submitted;
  const std::string exe = self_executable();
  if (!o.aggregate_only && slurm) {
    const std::string job_name = slurm_job_name(o.out);
    const std::map<std::string, std::string> queued = active_slurm_jobs(o.out, job_name);
    const std::vector<Job> collect = collection_jobs(grid, o.out, exe, queued);
    const TrainingPlan plan = training_jobs(grid, o, before, sources, threads, exe, /*collected=*/false, queued);
    spdlog::info(
        "experiment: {} runs in the grid, {} finished before, {} reused from other experiments, {} already in "
        "Slurm's queue, {} to submit ({} demonstration sets to collect first)",
        grid.runs.size(), plan.done, plan.reused, plan.queued, plan.jobs.size(), collect.size());
    if (!collect.empty() || !plan.jobs.empty()) {
      SlurmOptions slurm_options;
      slurm_options.experiment_dir = o.out;
      slurm_options.job_name = job_name;
      slurm_options.extra_args = o.slurm_args;
      slurm_options.cpus_per_task = threads;
      if (!o.wait)
        slurm_options.aggregate_argv = {exe,     "experiment", "--grid",          o.out + "/grid.json",
                                        "--out", o.out,        "--aggregate-only"};
      const SlurmSubmission s = submit_to_slurm(collect, plan.jobs, slurm_options);
      submitted = {{"folder", s.folder},
                   {"collect_job", s.collect_job},
                   {"train_job", s.train_job},
                   {"aggregate_job", s.aggregate_job}};
      spdlog::info("experiment: submitted to Slurm (collect {}, train {}, aggregate {}); scripts in {}",
                   s.collect_job.empty() ? "-" : s.collect_job, s.train_job.empty() ? "-" : s.train_job,
                   s.aggregate_job.empty() ? "-" : s.aggregate_job, s.folder);
    }
    if (!o.wait) {
      nlohmann::json summary = {{"runs", grid.runs.size()}, {"finished", plan.done}, {"submitted", submitted}};
      data::write_json(o.out + "/submission.json", summary);
      spdlog::info(
          "experiment: `seil experiment --grid {} --out {} --status` follows the jobs; results.csv, "
          "table.md and the plots appear when the last one ends",
          o.grid, o.out);
      return summary;
    }
    wait_for_slurm(o.out, job_name);
  } else if (!o.aggregate_only) {
    PoolOutcome c = run_pool(to_deque(collection_jobs(grid, o.out, exe, {})), parallel);
    failed = c.failed;
    interrupted = c.interrupted;
    if (!interrupted) {
      const TrainingPlan plan = training_jobs(grid, o, before, sources, threads, exe, /*collected=*/true, {});
      spdlog::info(
          "experiment: {} runs in the grid, {} finished before, {} reused from other experiments, {} to run now "
          "({} at once, {} threads each)",
          grid.runs.size(), plan.done, plan.reused, plan.jobs.size(), parallel, threads);
      PoolOutcome t = run_pool(to_deque(plan.jobs), parallel);
      failed.insert(failed.end(), t.failed.begin(), t.failed.end());
      interrupted = t.interrupted;
    }
  }

  // Aggregate whatever exists, finished or not.
  const std::vector<RunResult> results = read_results(grid, o.out);
  const std::vector<CellSummary> cells = summarise(results);
  const std::string table = results_table_markdown(grid, cells);
  const std::string paper = paper_table_markdown(grid, cells);
  data::write_text_file(o.out + "/results.csv", results_csv(results));
  data::write_text_file(o.out + "/table.md",
                        "Best success rate (%), mean ± standard error over seeds:\n\n" + table +
                            (paper.empty() ? ""
                                           : "\nThe paper's Table I for the same cells (paper protocol, mean of four "
                                             "runs; \"-\": not in the paper):\n\n" +
                                                 paper));
  data::write_text_file(o.out + "/cells.csv", cells_csv(cells));
  data::write_text_file(o.out + "/curves.csv", curves_csv(convergence_curves(results)));
  const PlotOutcome plots = draw_experiment_plots(o.out);
  if (!plots.error.empty()) spdlog::warn("experiment: no plots: {}", plots.error);
  int finished = 0;
  for (const RunResult& r : results) finished += r.status == RunStatus::kDone;
  nlohmann::json summary = {{"runs", results.size()},     {"finished", finished},       {"failed", failed},
                            {"interrupted", interrupted}, {"seconds", clock.seconds()}, {"plots", plots.written}};
  if (!plots.error.empty()) summary["plot_error"] = plots.error;
  data::write_json(o.out + "/summary.json", summary);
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

nlohmann::json experiment_status(const ExperimentOptions& o) {
  const Grid grid = read_grid(o.grid);
  const std::vector<RunResult> results = read_results(grid, o.out);
  const bool submitted = std::filesystem::exists(o.out + "/slurm");
  const std::map<std::string, std::string> queued =
      submitted ? active_slurm_jobs(o.out, slurm_job_name(o.out)) : std::map<std::string, std::string>{};
  nlohmann::json runs = nlohmann::json::array();
  std::map<std::string, int> counts;
  std::string table;
  std::vector<std::string> mismatched;
  for (std::size_t i = 0; i < grid.runs.size(); ++i) {
    // A folder made with other settings is neither done nor resumable: the grid refuses it.
    const std::string field = results[i].mismatch.empty() ? "" : results[i].mismatch.substr(1);
    const std::string folder_state = field.empty() ? name_of(results[i].status) : "mismatch";
    if (!field.empty()) mismatched.push_back(grid.runs[i].dir + " (field '" + field + "')");
    const auto q = queued.find(grid.runs[i].dir);
    const std::string slurm_state = q == queued.end() ? "" : q->second;
    ++counts[slurm_state.empty() ? folder_state : slurm_state];
    runs.push_back({{"run", grid.runs[i].dir},
                    {"folder", folder_state},
                    {"steps_done", results[i].steps_done},
                    {"steps", results[i].steps},
                    {"mismatch", field},
                    {"slurm", slurm_state}});
    table += fmt::format("{:<60} {:<8} {:>6}/{:<6} {}\n", grid.runs[i].dir, folder_state, results[i].steps_done,
                         results[i].steps, slurm_state);
  }
  for (const auto& [label, state] : queued) {
    if (label.rfind("collect ", 0) == 0 || label == "aggregate") table += fmt::format("{:<60} {}\n", label, state);
  }
  std::string totals;
  for (const auto& [state, n] : counts) totals += (totals.empty() ? "" : ", ") + std::to_string(n) + " " + state;
  std::printf("%s%zu runs: %s\n", table.c_str(), grid.runs.size(), totals.c_str());
  if (!mismatched.empty()) {
    std::printf(
        "%zu run folders were made with other settings than the grid gives them, and the grid refuses them "
        "until they are moved aside: %s\n",
        mismatched.size(), fmt::format("{}", fmt::join(mismatched, ", ")).c_str());
  }
  return {{"runs", runs}, {"counts", counts}};
}

}  // namespace seil::experiment
