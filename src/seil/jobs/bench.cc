#include "seil/jobs/bench.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <torch/cuda.h>

#include <filesystem>
#include <sstream>
#include <vector>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/json_file.h"
#include "seil/experiment/child_process.h"
#include "seil/jobs/collect.h"
#include "seil/nn/precision.h"
#include "seil/perf/pipeline_bench.h"
#include "seil/train/run_files.h"

namespace seil::jobs {
namespace {

// The public reference implementation's costs on the development machine
// measured on the development machine (docs/performance.md), in ms.
struct ReferenceFigure {
  const char* path;  // JSON pointer into summary.json
  double ms;
  const char* what;
};
const ReferenceFigure kReference[] = {
    {"/observation_ms", 106.2, "one real-step observation: depth images -> points -> projected image"},
    {"/projection_ms", 55.1, "projection to the 128 x 128 gripper image, hole filling included"},
    {"/simulated_observation_ms", 66.1, "one simulated (TS) observation from the cached cloud"},
    {"/ts_transition_ms", 549.0,
     "inserting one transition with TS n = 4 (the reference also stores 64 rotations each)"},
    {"/augment_ms", 0.72, "one rotated 128 x 128 image"},
    {"/train_step_ms/seil_paper_b128", 5706.0, "D4 policy (n_hidden 64) training step, batch 128"},
    {"/train_step_ms/seil_paper_b32", 1699.0, "the same, batch 32"},
    {"/train_step_ms/cnn_paper_b128", 1244.0, "CNN policy training step, batch 128"},
    {"/inference_ms/seil_paper", 25.3, "D4 policy batch-1 inference, eval mode (cached filters)"},
    {"/inference_ms/cnn_paper", 29.2, "CNN policy batch-1 inference"},
};

std::string comparison_markdown(const nlohmann::json& s) {
  std::ostringstream md;
  md << "| figure | seil (ms) | reference (ms) | reference / seil | what the reference figure is |\n"
     << "|---|---:|---:|---:|---|\n";
  for (const ReferenceFigure& r : kReference) {
    const double ours = s.at(nlohmann::json::json_pointer(r.path)).get<double>();
    md << fmt::format("| `{}` | {:.3f} | {:.1f} | {:.1f}x | {} |\n", r.path + 1, ours, r.ms, r.ms / ours, r.what);
  }
  md << "\nthreads " << s["threads"] << ", device " << s["device"].get<std::string>() << ", precision "
     << s["precision"].get<std::string>() << ", libtorch " << s["libtorch"].get<std::string>()
     << (s["quick"].get<bool>() ? " (--quick: reduced sizes, not comparable)" : "") << "\n"
     << "\ncpu: " << s["cpu"].get<std::string>() << "\n";
  // The cpu protocol's figures are bf16 whatever --precision says.
  if (s["device"] == "cpu" && !s["bf16_units"].get<bool>()) {
    md << "\nThis processor has no AVX512_BF16 or AMX units: oneDNN emulates bf16, and the bf16 figures are "
          "mostly slower than fp32 here (compare train_step_ms_fp32 and inference_ms_fp32 in summary.json).\n";
  }
  return md.str();
}

// Peak resident memory of a short `seil train` at `protocol`, in its own process.
double training_peak_rss_mb(const BenchOptions& o, const std::string& demos, const std::string& protocol) {
  const std::string dir = o.out + "/work/train_" + protocol;
  std::filesystem::remove_all(dir + "/run");  // a run left by an earlier bench would resume, not train
  prepare_out_dir(dir);
  nlohmann::json config = {{"protocol", protocol}, {"steps", o.quick ? 2 : 10}, {"eval_episodes", 0}, {"log_every", 1}};
  if (protocol == "paper") config["precision"] = o.precision;
  if (o.quick) config["batch_size"] = 8;
  data::write_json(dir + "/bench_config.json", config);
  const std::string log = dir + "/train.log";
  const pid_t pid = experiment::start_process(
      {experiment::self_executable(), "train", "--data", demos, "--method", "seil", "--protocol", protocol, "--config",
       dir + "/bench_config.json", "--out", dir + "/run", "--device", o.device},
      log);
  const int code = experiment::wait_child(pid);
  if (code != 0)
    throw Error("bench: the " + protocol + "-protocol training run failed (exit " + std::to_string(code) + "); see " +
                log);
  // The run's own figure: a forked child's ru_maxrss would include this (larger) process.
  return train::read_train_summary(dir + "/run/summary.json").peak_rss_mb;
}

}  // namespace

nlohmann::json run_bench(const BenchOptions& o) {
  if (o.threads < 1) throw Error("--threads must be at least 1, got " + std::to_string(o.threads));
  if (o.device != "cpu" && o.device != "cuda") throw Error("--device must be cpu or cuda, got '" + o.device + "'");
  if (o.device == "cuda" && !torch::cuda::is_available()) throw Error("bench: --device cuda but no CUDA device here");
  parse_enum<nn::Precision>(o.precision, "precision");
  const OutDirLock lock = lock_out_dir(o.out, "seil bench");
  data::write_json(o.out + "/config.json", {{"command", "bench"},
                                            {"out", o.out},
                                            {"device", o.device},
                                            {"threads", o.threads},
                                            {"precision", o.precision},
                                            {"quick", o.quick}});
  Stopwatch clock;
  perf::PipelineBenchOptions p;
  p.quick = o.quick;
  p.threads = o.threads;
  p.device = o.device;
  p.precision = o.precision;
  p.report = o.out + "/benchmark.json";
  p.log = [](const std::string& line) {
    spdlog::info("bench: {}", line);
    throw_if_interrupted();
  };
  nlohmann::json summary = perf::measure_pipeline(p);

  CollectOptions collect;
  collect.task = "block_stacking";
  collect.episodes = o.quick ? 2 : 10;
  collect.seed = 0;
  collect.out = o.out + "/work/demos";
  run_collect(collect);
  summary["peak_rss_mb"] = nlohmann::json::object();
  for (const std::string protocol : {"cpu", "paper"}) {
    const double mb = training_peak_rss_mb(o, collect.out + "/demos.h5", protocol);
    summary["peak_rss_mb"][protocol] = mb;
    spdlog::info("bench: peak_rss_mb/{:<22} {:10.1f} MB", protocol, mb);  // aligned with the timings
  }
  const std::vector<std::string> inconsistent = perf::inconsistent_figures(summary);
  for (const std::string& line : inconsistent) spdlog::warn("bench: figures out of order (a busy machine?): {}", line);
  if (inconsistent.empty()) spdlog::info("bench: the figures order as their work does (a batch above one sample, ...)");
  summary["seconds"] = clock.seconds();
  data::write_json(o.out + "/summary.json", summary);
  data::write_text_file(o.out + "/comparison.md", comparison_markdown(summary));
  spdlog::info("bench: {} figures in {:.0f} s -> {}/summary.json, comparison.md, benchmark.json", summary.size(),
               clock.seconds(), o.out);
  return summary;
}

}  // namespace seil::jobs
