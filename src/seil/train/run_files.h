#pragma once
// The files of a training run's folder, one struct per file kind with its JSON conversion
// defined once (run_files.cc): the trainer writes them through these and every reader (the
// experiment's results, the benchmark, the commands) reads them through the same, so a
// renamed key is a compile error, not a silent miss.
//
//   OUT/config.json    RunConfig     what the run was asked to do
//   OUT/metrics.jsonl  per line {"step", "loss"} or {"eval": EvalRecord}, as training goes
//   OUT/summary.json   TrainSummary  what the finished run measured
//
// Readers accept files written before a key existed: a missing key takes the default below.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "seil/data/json_fields.h"

namespace seil::train {

// An evaluation as the summary keeps it: when, and how well.
struct EvalPoint {
  int step = 0;
  double success_rate = 0.0;
};

// One closed-loop evaluation during training (metrics.jsonl, the checkpoint's history).
struct EvalRecord {
  int step = 0;
  double success_rate = 0.0;
  int successes = 0, episodes = 0;
  double mean_steps = 0.0;
  double seconds = 0.0;
  EvalPoint point() const { return {step, success_rate}; }
};

// The training buffer the run built (data/training_buffer.h) and its Transition Simulation.
struct BufferSummary {
  std::size_t samples = 0;
  int expert = 0, simulated = 0, balanced = 0;
  int rejected_workspace = 0, rejected_collision = 0, rejected_holding = 0;
  int pauses = 0;  // expert steps TS left alone (buffer/ts/min_motion)
  double build_seconds = 0.0;
  std::size_t bytes = 0;
};

struct CheckpointPaths {
  std::string best, last;
};

struct TrainSummary {
  std::string method, protocol, task;
  int demos = 0;
  std::vector<std::uint64_t> demo_seeds;  // which demonstrations, in order: lets a grid reuse the run
  int steps = 0;                          // gradient steps taken
  std::vector<EvalPoint> evals;           // in step order
  double best_success_rate = -1.0;        // -1: no evaluation
  int best_step = -1;
  std::optional<double> last_success_rate;  // null: no evaluation
  double train_seconds = 0.0, eval_seconds = 0.0;
  double peak_rss_mb = 0.0;
  std::string cpu;  // the processor of the (last) process: timings compare only on one
  BufferSummary buffer;
  CheckpointPaths checkpoints;
};

// config.json of a run. `train` is the TrainConfig as train_config.h writes and reads it
// (with its own rules for settings a saved run predates); `simulation` as sim/config_json.h.
struct RunConfig {
  std::string command = "train";
  std::string data, out;
  int max_demos = 0;  // the first N demonstrations of `data` (0: all)
  std::string task;
  nlohmann::json train = nlohmann::json::object();
  nlohmann::json simulation = nlohmann::json::object();
};

// Each file kind's keys, in the order they are written (data/json_fields.h).
template <class F>
void fields(EvalRecord& s, F&& f) {
  f("step", s.step);
  f("success_rate", s.success_rate);
  f("successes", s.successes);
  f("episodes", s.episodes);
  f("mean_steps", s.mean_steps);
  f("seconds", s.seconds);
}
template <class F>
void fields(EvalPoint& s, F&& f) {
  f("step", s.step);
  f("success_rate", s.success_rate);
}
template <class F>
void fields(BufferSummary& s, F&& f) {
  f("samples", s.samples);
  f("expert", s.expert);
  f("simulated", s.simulated);
  f("balanced", s.balanced);
  f("rejected_workspace", s.rejected_workspace);
  f("rejected_collision", s.rejected_collision);
  f("rejected_holding", s.rejected_holding);
  f("pauses", s.pauses);
  f("build_seconds", s.build_seconds);
  f("bytes", s.bytes);
}
template <class F>
void fields(CheckpointPaths& s, F&& f) {
  f("best", s.best);
  f("last", s.last);
}
template <class F>
void fields(TrainSummary& s, F&& f) {
  f("method", s.method);
  f("protocol", s.protocol);
  f("task", s.task);
  f("demos", s.demos);
  f("demo_seeds", s.demo_seeds);
  f("steps", s.steps);
  f("evals", s.evals);
  f("best_success_rate", s.best_success_rate);
  f("best_step", s.best_step);
  f("last_success_rate", s.last_success_rate);
  f("train_seconds", s.train_seconds);
  f("eval_seconds", s.eval_seconds);
  f("peak_rss_mb", s.peak_rss_mb);
  f("cpu", s.cpu);
  f("buffer", s.buffer);
  f("checkpoints", s.checkpoints);
}
template <class F>
void fields(RunConfig& s, F&& f) {
  f("command", s.command);
  f("data", s.data);
  f("out", s.out);
  f("max_demos", s.max_demos, 0, std::numeric_limits<int>::max());
  f("task", s.task);
  f("train", s.train);
  f("simulation", s.simulation);
}
SEIL_JSON_FIELDS(EvalRecord)
SEIL_JSON_FIELDS(EvalPoint)
SEIL_JSON_FIELDS(BufferSummary)
SEIL_JSON_FIELDS(CheckpointPaths)
SEIL_JSON_FIELDS(TrainSummary)
SEIL_JSON_FIELDS(RunConfig)

// Read a file of that kind; throw seil::Error naming the file and the field that is missing,
// mistyped or (for a RunConfig) not one of its keys.
TrainSummary read_train_summary(const std::string& path);
RunConfig read_run_config(const std::string& path);
// A parsed object as a RunConfig, with the same checks (`source` names it in errors).
RunConfig run_config_of(const nlohmann::json& j, const std::string& source);

// The evaluations of metrics.jsonl, last entry per step (one logged just before a kill is
// logged again when the run resumes from the checkpoint before it); a torn last line from an
// interruption is skipped. Empty when the file is missing.
std::vector<EvalRecord> read_metrics_evals(const std::string& path);
// One line of metrics.jsonl.
nlohmann::json metrics_eval_line(const EvalRecord& e);
nlohmann::json metrics_loss_line(int step, double loss);

}  // namespace seil::train
