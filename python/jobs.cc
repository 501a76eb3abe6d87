// The commands as functions (seil.collect, seil.train, seil.evaluate) returning their
// summaries, and the closed-loop evaluation of a Python policy.
#include <pybind11/stl.h>

#include "bindings.h"
#include "observation.h"
#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/eval/evaluator.h"
#include "seil/jobs/collect.h"
#include "seil/jobs/eval.h"
#include "seil/jobs/train.h"
#include "seil/obs/projection.h"
#include "seil/tasks/registry.h"

namespace seil::python {
namespace {

py::object collect(const std::string& task, int episodes, std::uint64_t seed, const std::string& out,
                   int camera_resolution, int workers, bool video) {
  jobs::CollectOptions o;
  o.task = task;
  o.episodes = episodes;
  o.seed = seed;
  o.out = out;
  o.camera_resolution = camera_resolution;
  o.workers = workers;
  o.video = video;
  jobs::CollectSummary summary;
  run_interruptible([&] { summary = jobs::run_collect(o); });
  return to_python(summary);
}

py::object train(const std::string& data, const std::string& out, const std::string& method,
                 const std::string& protocol, int steps, std::optional<std::uint64_t> seed, int demos,
                 int eval_episodes, int eval_every, const std::string& config, const std::string& device) {
  jobs::TrainOptions o;
  o.data = data;
  o.out = out;
  o.method = method;
  o.protocol = protocol;
  o.steps = steps;
  o.seed = seed;
  o.demos = demos;
  o.eval_episodes = eval_episodes;
  o.eval_every = eval_every;
  o.config_file = config;
  o.device = device;
  train::TrainSummary summary;
  with_file(data, [&] { run_interruptible([&] { summary = jobs::run_train(o); }); });
  return to_python(summary);
}

py::object evaluate_checkpoint(const std::string& checkpoint, const std::string& policy, const std::string& task,
                               int episodes, std::uint64_t seed, const std::string& out, int workers, bool video,
                               const std::string& device, int max_steps) {
  jobs::EvalRunOptions o;
  o.checkpoint = checkpoint;
  o.policy = policy;
  o.task = task;
  o.episodes = episodes;
  o.seed = seed;
  o.out = out;
  o.workers = workers;
  o.video = video;
  o.device = device;
  o.max_steps = max_steps;
  jobs::EvalSummary summary;
  auto run = [&] { run_interruptible([&] { summary = jobs::run_eval(o); }); };
  if (checkpoint.empty()) {
    run();
  } else {
    with_file(checkpoint, run);
  }
  return to_python(summary);
}

// The evaluator's episodes with a Python callable choosing every action from the observation
// dictionary Environment.observation() gives.
py::object evaluate_callback(const py::object& policy, const std::string& task, int episodes, std::uint64_t seed,
                             const std::vector<std::uint64_t>& exclude, int cameras, int image_size, double extent,
                             const py::object& on_episode_start, int max_steps) {
  sim::SimulationConfig sim;
  sim.rig = sim::CameraRigConfig::reference(cameras);
  tasks::Environment env(tasks::make_task(task), sim);
  env.set_max_steps(max_steps);
  obs::ObservationConfig observation;
  observation.size_px = image_size;
  observation.extent_m = extent;
  eval::EvalOptions options;
  options.episodes = episodes;
  options.seed = seed;
  options.excluded_seeds.insert(exclude.begin(), exclude.end());
  if (!on_episode_start.is_none()) {
    options.on_episode_start = [&on_episode_start](std::uint64_t episode_seed) {
      const py::gil_scoped_acquire gil;
      on_episode_start(episode_seed);
    };
  }
  options.on_episode = [](int, const Episode&) { throw_if_interrupted(); };
  const tasks::PolicyFn act = [&](const Observation& o) {
    throw_if_interrupted();
    const PointCloud cloud = fuse_frames(o.frames);
    const ObservationImage image = obs::project(cloud, o.robot, observation);
    const py::gil_scoped_acquire gil;
    return action_of(policy(observation_dict(o, cloud, image)));
  };
  eval::EvalResult r;
  run_interruptible([&] { r = eval::evaluate(env, act, options); });
  jobs::EvalSummary summary{task, r.episodes, r.successes, r.success_rate, r.mean_steps, r.seconds, {}};
  for (int i = 0; i < r.episodes; ++i)
    summary.per_episode.push_back({r.seeds[i], static_cast<bool>(r.success[i]), r.steps[i]});
  return to_python(summary);
}

}  // namespace

void bind_jobs(py::module_& m) {
  m.def("collect", &collect, py::arg("task"), py::arg("episodes"), py::arg("seed"), py::arg("out"),
        py::arg("camera_resolution") = 256, py::arg("workers") = 0, py::arg("video") = false, R"doc(
`seil collect`: `episodes` successful expert demonstrations of `task` into OUT/demos.h5 (with
OUT/config.json and OUT/summary.json). Returns the summary: task, episodes, attempts, successes,
failures, success_rate, mean_steps, mean_steps_stored, seconds, file, file_bytes.)doc");
  m.def("train", &train, py::arg("data"), py::arg("out"), py::arg("method") = "seil", py::arg("protocol") = "cpu",
        py::arg("steps") = 0, py::arg("seed") = py::none(), py::arg("demos") = 0, py::arg("eval_episodes") = -1,
        py::arg("eval_every") = 0, py::arg("config") = "", py::arg("device") = "", R"doc(
`seil train`: trains `method` on the demonstration file `data` into the folder `out` (best.ckpt,
last.ckpt, metrics.jsonl, config.json, summary.json), resuming an interrupted run there. steps,
eval_episodes, eval_every: 0 or -1 keep the protocol's; config: a JSON file of settings.
Returns the summary (method, task, demos, steps, evals, best_success_rate, train_seconds, ...).)doc");
  m.def("_evaluate_checkpoint", &evaluate_checkpoint, py::arg("checkpoint"), py::arg("policy"), py::arg("task"),
        py::arg("episodes"), py::arg("seed"), py::arg("out"), py::arg("workers"), py::arg("video"), py::arg("device"),
        py::arg("max_steps"));
  m.def("_evaluate_callback", &evaluate_callback, py::arg("policy"), py::arg("task"), py::arg("episodes"),
        py::arg("seed"), py::arg("exclude"), py::arg("cameras"), py::arg("image_size"), py::arg("extent"),
        py::arg("on_episode_start"), py::arg("max_steps"));
  m.def(
      "evaluation_seeds",
      [](int episodes, std::uint64_t seed, const std::vector<std::uint64_t>& exclude) {
        eval::EvalOptions options;
        options.episodes = episodes;
        options.seed = seed;
        options.excluded_seeds.insert(exclude.begin(), exclude.end());
        return eval::evaluation_seeds(options);
      },
      py::arg("episodes"), py::arg("seed") = 2000003, py::arg("exclude") = std::vector<std::uint64_t>{},
      "The initial-state seeds seil.evaluate() and `seil eval` run, in order, skipping `exclude`.");
}

}  // namespace seil::python
