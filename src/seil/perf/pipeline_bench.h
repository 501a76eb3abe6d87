#pragma once
// `seil bench`'s measurements of every stage of the pipeline, each the median of repetitions
// timed by Google Benchmark's runner after warm-up calls: simulation, observation, Transition
// Simulation, augmentation, batch assembly, training steps and batch-1 inference of the
// policies. The keys and their meaning are listed in docs/performance.md; figures are
// milliseconds unless named otherwise.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace seil::perf {

struct PipelineBenchOptions {
  bool quick = false;  // a seconds-long subset at reduced sizes (checks that it works)
  int threads = 2;     // tensor-library threads of training steps and inference
  std::string device = "cpu";
  std::string precision = "bf16";               // of the paper-protocol networks (the cpu protocol uses its own)
  std::string report;                           // the file of Google Benchmark's JSON report (every repetition)
  std::function<void(const std::string&)> log;  // one line per measured figure
};

// Every figure but the training runs' peak memory (their own processes measure that).
nlohmann::json measure_pipeline(const PipelineBenchOptions& options);

// The orderings of figures that their work sizes imply (a batch of 128 costs more than one
// sample, ...), each work ratio 2x or more at the sizes the summary was measured at: one
// sentence for each that does not hold.
std::vector<std::string> inconsistent_figures(const nlohmann::json& summary);

}  // namespace seil::perf
