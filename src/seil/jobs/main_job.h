#pragma once
// `seil run [--task T] --out DIR`: the main job on embedded defaults. Collects 10 expert
// demonstrations, trains SEIL with the cpu protocol (evaluating as it goes), then evaluates
// the best checkpoint on 50 fresh episodes and prints the success rate.
#include <cstdint>
#include <optional>
#include <string>

#include "seil/jobs/collect.h"
#include "seil/jobs/eval.h"
#include "seil/train/run_files.h"

namespace seil::jobs {

struct RunOptions {
  std::string task = "block_in_bowl";
  std::string method = "seil";
  std::string protocol = "cpu";
  int demos = 10;
  int eval_episodes = 50;
  std::uint64_t seed = 0;
  int steps = 0;  // 0: the protocol's
  std::string out;
};

// OUT/summary.json of the main job: each stage's summary and the final success rate.
struct MainJobSummary {
  std::string task, method, protocol;
  std::optional<CollectSummary> collect;  // absent when a resumed run reused its demonstrations
  train::TrainSummary train;
  EvalSummary eval;
  double success_rate = 0.0;  // the final evaluation's
  double seconds = 0.0;
};
template <class F>
void fields(MainJobSummary& s, F&& f) {
  f("task", s.task);
  f("method", s.method);
  f("protocol", s.protocol);
  f("collect", s.collect);
  f("train", s.train);
  f("eval", s.eval);
  f("success_rate", s.success_rate);
  f("seconds", s.seconds);
}
SEIL_JSON_FIELDS(MainJobSummary)

MainJobSummary run_main_job(const RunOptions& options);

}  // namespace seil::jobs
