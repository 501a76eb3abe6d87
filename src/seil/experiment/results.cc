#include "seil/experiment/results.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "seil/experiment/paper_results.h"
#include "seil/train/methods.h"

namespace seil::experiment {
namespace {

std::string percent(double rate) { return fmt::format("{:.1f}", 100.0 * rate); }

}  // namespace

const std::vector<EnumName<RunStatus>>& enum_names(RunStatus) {
  static const std::vector<EnumName<RunStatus>> names = {
      {RunStatus::kPending, "pending"}, {RunStatus::kPartial, "partial"}, {RunStatus::kDone, "done"}};
  return names;
}

train::EvalPoint RunResult::best_eval() const {
  train::EvalPoint best{-1, -1.0};
  for (const train::EvalPoint& e : evals) {
    if (e.success_rate > best.success_rate) best = e;
  }
  return best;
}

std::vector<RunResult> read_results(const Grid& grid, const std::string& experiment_dir) {
  std::vector<RunResult> out;
  for (const GridRun& run : grid.runs) {
    RunResult r;
    r.task = run.task;
    r.variant = run.variant.name;
    r.method = run.variant.method;
    r.demos = run.demos;
    r.seed = run.seed;
    r.steps = run.config.steps;
    r.status = RunStatus::kPending;
    const std::string dir = experiment_dir + "/" + run.dir;
    try {
      if (std::filesystem::exists(dir + "/config.json")) {
        const train::RunConfig c = train::read_run_config(dir + "/config.json");
        if (!c.train.empty()) {
          r.mismatch = train::config_mismatch(
              train::saved_train_config_from_json(c.train, run.config, dir + "/config.json"), run.config);
        }
      }
    } catch (const std::exception& e) {
      r.mismatch = std::string("/(unreadable config.json: ") + e.what() + ")";
    }
    try {
      if (std::filesystem::exists(dir + "/summary.json")) {
        const train::TrainSummary s = train::read_train_summary(dir + "/summary.json");
        r.steps_done = s.steps;
        r.evals = s.evals;
        r.train_seconds = s.train_seconds;
        r.eval_seconds = s.eval_seconds;
        r.status = r.steps_done >= r.steps ? RunStatus::kDone : RunStatus::kPartial;
        r.demo_seeds = s.demo_seeds;
      } else {
        for (const train::EvalRecord& e : train::read_metrics_evals(dir + "/metrics.jsonl"))
          r.evals.push_back(e.point());
        if (!r.evals.empty()) {
          r.status = RunStatus::kPartial;
          r.steps_done = r.evals.back().step;
        }
      }
    } catch (const std::exception&) {
      r = RunResult{r.task, r.variant, r.method, r.demos,    r.seed, RunStatus::kPending, 0, r.steps,
                    {},     0.0,       0.0,      r.mismatch, {}};
    }
    out.push_back(std::move(r));
  }
  return out;
}

int find_reusable_run(const GridRun& run, const std::vector<std::uint64_t>& demo_seeds, const Grid& source,
                      const std::vector<RunResult>& source_results) {
  for (std::size_t i = 0; i < source.runs.size() && i < source_results.size(); ++i) {
    const GridRun& s = source.runs[i];
    const RunResult& r = source_results[i];
    // The source run's folder must hold what its own grid asked for, and have recorded
    // which demonstrations it used: without that, sameness cannot be checked.
    if (r.status != RunStatus::kDone || !r.mismatch.empty() || r.demo_seeds.empty()) continue;
    if (s.task != run.task || s.demos != run.demos || s.config.steps != run.config.steps) continue;
    if (!train::config_mismatch(s.config, run.config).empty() || r.demo_seeds != demo_seeds) continue;
    return static_cast<int>(i);
  }
  return -1;
}

MeanSe mean_and_se(const std::vector<double>& values) {
  MeanSe m;
  m.n = static_cast<int>(values.size());
  if (m.n == 0) return m;
  double sum = 0.0;
  for (double v : values) sum += v;
  m.mean = sum / m.n;
  if (m.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    m.se = std::sqrt(ss / (m.n - 1)) / std::sqrt(static_cast<double>(m.n));
  }
  return m;
}

std::vector<CellSummary> summarise(const std::vector<RunResult>& results) {
  std::vector<CellSummary> cells;
  std::map<std::tuple<std::string, std::string, int>, std::size_t> index;
  std::map<std::size_t, std::vector<double>> values;
  for (const RunResult& r : results) {
    const auto key = std::make_tuple(r.task, r.variant, r.demos);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, cells.size()).first;
      cells.push_back({r.task, r.variant, r.demos, {}, 0, 0});
    }
    CellSummary& c = cells[it->second];
    ++c.runs;
    if (r.status == RunStatus::kDone) ++c.finished;
    if (!r.evals.empty()) values[it->second].push_back(r.best_success_rate());
  }
  for (auto& [i, v] : values) cells[i].best = mean_and_se(v);
  return cells;
}

namespace {

// The Table I layout: a row per labelled variant, a column group per task with a column per
// demonstration count any of its cells has (ascending); `cell` gives each cell's text.
std::string grid_table_markdown(
    const Grid& grid, const std::vector<CellSummary>& cells,
    const std::vector<std::pair<std::string, std::string>>& rows,
    const std::function<std::string(const std::string& variant, const std::string& task, int demos)>& cell) {
  std::vector<std::pair<std::string, std::vector<int>>> columns;
  for (const std::string& task : grid.tasks) {
    std::vector<int> counts;
    for (const CellSummary& c : cells) {
      if (c.task == task && std::find(counts.begin(), counts.end(), c.demos) == counts.end()) counts.push_back(c.demos);
    }
    std::sort(counts.begin(), counts.end());
    columns.emplace_back(task, counts);
  }
  std::ostringstream md;
  md << "| method |";
  for (const auto& [task, counts] : columns) {
    for (int n : counts) md << " " << task << " " << n << " |";
  }
  md << "\n|---|";
  for (const auto& col : columns) {
    for (std::size_t i = 0; i < col.second.size(); ++i) md << "---:|";
  }
  md << "\n";
  for (const auto& [variant, label] : rows) {
    md << "| " << label << " |";
    for (const auto& [task, counts] : columns) {
      for (int n : counts) md << " " << cell(variant, task, n) << " |";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace

std::string results_table_markdown(const Grid& grid, const std::vector<CellSummary>& cells) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const std::string& variant : grid.variants) rows.emplace_back(variant, variant);
  return grid_table_markdown(grid, cells, rows,
                             [&cells](const std::string& variant, const std::string& task, int demos) {
                               const auto c = std::find_if(cells.begin(), cells.end(), [&](const CellSummary& c) {
                                 return c.task == task && c.variant == variant && c.demos == demos;
                               });
                               if (c == cells.end()) return std::string();
                               if (c->best.n == 0)
                                 return std::string(c->finished == c->runs ? "no evaluations" : "pending");
                               std::string text = percent(c->best.mean);
                               if (c->best.n > 1) text += " ± " + percent(c->best.se);
                               if (c->finished < c->runs)
                                 text += " (" + std::to_string(c->finished) + "/" + std::to_string(c->runs) + " done)";
                               return text;
                             });
}

std::string paper_table_markdown(const Grid& grid, const std::vector<CellSummary>& cells) {
  // A variant with settings of its own (an ablation the paper did not run, fp32, ...) has
  // no paper figure; one that is a method as it stands has that method's.
  std::vector<std::pair<std::string, std::string>> rows;
  std::map<std::string, std::string> method_of;
  for (const std::string& variant : grid.variants) {
    const auto run =
        std::find_if(grid.runs.begin(), grid.runs.end(), [&](const GridRun& r) { return r.variant.name == variant; });
    if (run == grid.runs.end() || !run->variant.config.empty()) continue;
    const std::string name = train::method_named(run->variant.method).paper_name;
    method_of[variant] = run->variant.method;
    rows.emplace_back(variant, variant == run->variant.method ? variant : variant + " (" + name + ")");
  }
  if (rows.empty()) return "";
  return grid_table_markdown(grid, cells, rows, [&](const std::string& variant, const std::string& task, int demos) {
    const std::optional<double> rate = paper_success_percent(task, method_of[variant], demos);
    return rate ? percent(*rate / 100.0) : std::string("-");
  });
}

std::string results_csv(const std::vector<RunResult>& results) {
  std::ostringstream csv;
  csv << "task,variant,method,demos,seed,status,steps_done,steps,best_success_rate,best_step,last_success_rate,"
         "evaluations,train_seconds,eval_seconds\n";
  for (const RunResult& r : results) {
    const train::EvalPoint best = r.best_eval();
    const std::string tail =
        fmt::format("{},{},{},{},{:.1f},{:.1f}", r.evals.empty() ? "" : std::to_string(best.success_rate), best.step,
                    r.evals.empty() ? "" : std::to_string(r.evals.back().success_rate), r.evals.size(), r.train_seconds,
                    r.eval_seconds);
    csv << r.task << "," << r.variant << "," << r.method << "," << r.demos << "," << r.seed << "," << name_of(r.status)
        << "," << r.steps_done << "," << r.steps << "," << tail << "\n";
  }
  return csv.str();
}

std::vector<Curve> convergence_curves(const std::vector<RunResult>& results) {
  std::vector<Curve> curves;
  for (const CellSummary& cell : summarise(results)) {
    std::vector<const RunResult*> runs;
    for (const RunResult& r : results) {
      if (r.task == cell.task && r.variant == cell.variant && r.demos == cell.demos && !r.evals.empty()) {
        runs.push_back(&r);
      }
    }
    Curve curve{cell.task, cell.variant, cell.demos, {}, {}};
    if (!runs.empty()) {
      for (const train::EvalPoint& p : runs.front()->evals) {
        std::vector<double> at_step;
        for (const RunResult* r : runs) {
          for (const train::EvalPoint& q : r->evals) {
            if (q.step == p.step) at_step.push_back(q.success_rate);
          }
        }
        if (at_step.size() != runs.size()) continue;  // not every seed has got this far
        const MeanSe m = mean_and_se(at_step);
        curve.points.push_back({p.step, m.mean});
        curve.se.push_back(m.se);
      }
    }
    curves.push_back(std::move(curve));
  }
  return curves;
}

std::string cells_csv(const std::vector<CellSummary>& cells) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "task,variant,demos,runs,finished,n,best_mean,best_se\n";
  for (const CellSummary& c : cells) {
    csv << c.task << "," << c.variant << "," << c.demos << "," << c.runs << "," << c.finished << "," << c.best.n << ","
        << c.best.mean << "," << c.best.se << "\n";
  }
  return csv.str();
}

std::string curves_csv(const std::vector<Curve>& curves) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "task,variant,demos,step,success_rate,se\n";
  for (const Curve& c : curves) {
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      csv << c.task << "," << c.variant << "," << c.demos << "," << c.points[i].step << "," << c.points[i].success_rate
          << "," << c.se[i] << "\n";
    }
  }
  return csv.str();
}

}  // namespace seil::experiment
