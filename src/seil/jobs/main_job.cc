#include "seil/jobs/main_job.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>

#include "seil/core/error.h"
#include "seil/core/output_dir.h"
#include "seil/core/stopwatch.h"
#include "seil/data/demo_file.h"
#include "seil/data/json_file.h"
#include "seil/jobs/collect.h"
#include "seil/jobs/eval.h"
#include "seil/jobs/train.h"
#include "seil/tasks/registry.h"

namespace seil::jobs {

MainJobSummary run_main_job(const RunOptions& o) {
  TrainOptions train;
  train.method = o.method;
  train.protocol = o.protocol;
  train.out = o.out + "/train";
  train.seed = o.seed;
  train.steps = o.steps;
  train_setup_of(train);  // a bad method or protocol fails now, not after the collection
  tasks::make_task(o.task);
  const std::string demos = o.out + "/collect/demos.h5";
  if (std::filesystem::exists(demos)) {
    // A resumed run keeps its demonstrations, which must be the ones this run asks for.
    const data::DemoFileHeader header = data::read_demo_header(demos);
    const nlohmann::json& kwargs = header.env_args.at("env_kwargs");
    const std::string task = header.env_args.value("env_name", std::string("?"));
    if (!kwargs.contains("seed") || !kwargs["seed"].is_number_unsigned()) {
      throw Error(demos + ": field 'env_args/env_kwargs/seed': expected the collection's seed, got " +
                  (kwargs.contains("seed") ? data::json_excerpt(kwargs["seed"]) : std::string("nothing")));
    }
    const std::uint64_t seed = kwargs["seed"].get<std::uint64_t>();
    if (task != o.task || header.num_demos != o.demos || seed != o.seed) {
      throw Error(demos + " holds " + std::to_string(header.num_demos) + " demonstrations of " + task + " from seed " +
                  std::to_string(seed) + ", not the " + std::to_string(o.demos) + " of " + o.task + " from seed " +
                  std::to_string(o.seed) + " this run asks for: use another --out");
    }
  }
  const OutDirLock lock = lock_out_dir(o.out, "seil run");
  data::write_json(o.out + "/config.json", {{"command", "run"},
                                            {"task", o.task},
                                            {"method", o.method},
                                            {"protocol", o.protocol},
                                            {"demos", o.demos},
                                            {"eval_episodes", o.eval_episodes},
                                            {"seed", o.seed},
                                            {"steps", o.steps},
                                            {"out", o.out}});
  Stopwatch clock;
  MainJobSummary summary;
  summary.task = o.task;
  summary.method = o.method;
  summary.protocol = o.protocol;

  if (std::filesystem::exists(demos)) {
    spdlog::info("run: reusing {}", demos);
  } else {
    CollectOptions collect;
    collect.task = o.task;
    collect.episodes = o.demos;
    collect.seed = o.seed;
    collect.out = o.out + "/collect";
    summary.collect = run_collect(collect);
  }

  train.data = demos;
  summary.train = run_train(train);

  EvalRunOptions eval;
  eval.checkpoint = o.out + "/train/best.ckpt";
  eval.episodes = o.eval_episodes;
  eval.seed = o.seed + 2000003;  // fresh initial states: neither the demonstrations' nor training's evaluations'
  eval.out = o.out + "/eval";
  summary.eval = run_eval(eval);
  summary.success_rate = summary.eval.success_rate;
  summary.seconds = clock.seconds();
  data::write_json(o.out + "/summary.json", summary);
  spdlog::info("run: {} on {} from {} demonstrations: success rate {:.0f} % over {} episodes ({:.0f} s in all)",
               o.method, o.task, o.demos, 100 * summary.success_rate, o.eval_episodes, clock.seconds());
  return summary;
}

}  // namespace seil::jobs
