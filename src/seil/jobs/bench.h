#pragma once
// `seil bench --out DIR [--device cpu|cuda] [--threads N] [--precision bf16|fp32] [--quick]`:
// every stage of the pipeline timed (src/seil/perf/pipeline_bench.h), the peak memory of a
// short training run at each protocol (in a process of its own), DIR/summary.json,
// DIR/comparison.md (seil beside the reference implementation's figures on this machine) and
// DIR/benchmark.json (Google Benchmark's report of every repetition).
#include <nlohmann/json.hpp>
#include <string>

namespace seil::jobs {

struct BenchOptions {
  std::string out;
  std::string device = "cpu";
  int threads = 2;
  std::string precision = "bf16";
  bool quick = false;
};

nlohmann::json run_bench(const BenchOptions& options);

}  // namespace seil::jobs
