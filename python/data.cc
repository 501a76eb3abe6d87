// seil.DemoFile: a demonstration file's episodes as numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>

#include "bindings.h"
#include "observation.h"
#include "seil/augment/transition_simulation.h"
#include "seil/core/error.h"
#include "seil/data/demo_file.h"
#include "seil/data/demo_upgrade.h"
#include "seil/obs/projection.h"
#include "seil/sim/config_json.h"

namespace seil::python {
namespace {

class PyDemoFile {
 public:
  explicit PyDemoFile(std::string path) : path_(std::move(path)) {
    with_file(path_, [&] { header_ = data::read_demo_header(path_); });
  }

  int size() const { return header_.num_demos; }
  const std::string& path() const { return path_; }
  std::string task() const { return header_.env_args.value("env_name", std::string()); }

  py::array_t<std::int64_t> steps() {
    py::array_t<std::int64_t> out(size());
    for (int i = 0; i < size(); ++i) out.mutable_data()[i] = static_cast<std::int64_t>(episode_at(i).num_steps());
    return out;
  }

  py::dict episode(int index) {
    const Episode& e = episode_at(index);
    const py::ssize_t t = static_cast<py::ssize_t>(e.num_steps()), n = t + 1;
    py::array_t<double> actions({t, py::ssize_t{5}});
    py::array_t<float> normalized({t, py::ssize_t{5}});
    for (py::ssize_t s = 0; s < t; ++s) {
      const Action& a = e.actions[s];
      const double metric[5] = {a.p_open, a.dx, a.dy, a.dz, a.dyaw};
      const NormalizedAction u = normalize(a, limits_);
      for (int d = 0; d < 5; ++d) {
        actions.mutable_at(s, d) = metric[d];
        normalized.mutable_at(s, d) = u[d];
      }
    }
    py::array_t<double> poses({n, py::ssize_t{4}});
    py::array_t<double> opening(n);
    py::array_t<bool> holding(n);
    for (py::ssize_t s = 0; s < n; ++s) {
      const RobotState& r = e.observations[s].robot;
      poses.mutable_at(s, 0) = r.pose.x;
      poses.mutable_at(s, 1) = r.pose.y;
      poses.mutable_at(s, 2) = r.pose.z;
      poses.mutable_at(s, 3) = r.pose.yaw;
      opening.mutable_at(s) = r.opening;
      holding.mutable_at(s) = r.holding;
    }
    py::dict d;
    d["seed"] = e.seed;
    d["success"] = e.success;
    d["actions"] = actions;
    d["actions_normalized"] = normalized;
    d["poses"] = poses;
    d["opening"] = opening;
    d["holding"] = holding;
    return d;
  }

  py::array_t<double> actions(int index) { return episode(index)["actions"].cast<py::array_t<double>>(); }

  py::array_t<float> cloud(int index, int step) { return cloud_array(state_cloud(observation_at(index, step), {})); }

  py::list clouds(int index) {
    py::list out;
    const Episode& e = episode_at(index);
    for (const Observation& o : e.observations) out.append(cloud_array(state_cloud(o, {})));
    return out;
  }

  py::dict observation(int index, int step, int image_size, double extent) {
    const Observation& o = observation_at(index, step);
    obs::ObservationConfig config;
    config.size_px = image_size;
    config.extent_m = extent;
    const PointCloud cloud = state_cloud(o, {});
    return observation_dict(o, cloud, obs::project(cloud, o.robot, config));
  }

  py::dict header() const {
    py::dict d;
    d["env_args"] = to_python(header_.env_args);
    d["episodes"] = header_.num_demos;
    d["total_steps"] = header_.total_samples;
    d["seeds"] = header_.seeds;
    d["checksum_verified"] = header_.checksum_verified;
    d["action_limits"] =
        py::dict(py::arg("dpos_m") = header_.limits.dpos_m, py::arg("drot_rad") = header_.limits.drot_rad);
    return d;
  }

  // One episode is kept: a step's camera frames make episodes large.
  const Episode& episode_at(int index) {
    if (index < 0 || index >= size()) {
      throw py::index_error(path_ + ": episode " + std::to_string(index) + " of " + std::to_string(size()));
    }
    if (cached_index_ != index) {
      cached_.reset();
      const py::gil_scoped_release release;
      cached_ = std::make_unique<Episode>(data::read_demo(path_, index, &limits_));
      cached_index_ = index;
    }
    return *cached_;
  }
  const Observation& observation_at(int index, int step) {
    const Episode& e = episode_at(index);
    if (step < 0 || static_cast<std::size_t>(step) >= e.observations.size()) {
      throw py::index_error(path_ + ": episode " + std::to_string(index) + " has observations 0.." +
                            std::to_string(e.observations.size() - 1) + ", not " + std::to_string(step));
    }
    return e.observations[step];
  }
  // The action limits of the last episode read.
  const ActionLimits& limits() const { return limits_; }
  Workspace workspace() const { return sim::simulation_config_of_env_args(header_.env_args, path_).workspace; }

 private:
  std::string path_;
  data::DemoFileHeader header_;
  ActionLimits limits_;
  std::unique_ptr<Episode> cached_;
  int cached_index_ = -1;
};

// Algorithm 1 on one expert transition of a file, each sample rendered as the training buffer
// renders it.
py::dict transition_simulation(PyDemoFile& demos, int episode, int step, int breadth, int depth, double sigma,
                               std::uint64_t seed, bool validity_check, bool data_balancing, int image_size,
                               double extent, bool holding, double min_motion) {
  const Episode& e = demos.episode_at(episode);
  if (step < 0 || static_cast<std::size_t>(step) >= e.num_steps()) {
    throw py::index_error(demos.path() + ": episode " + std::to_string(episode) + " has transitions 0.." +
                          std::to_string(e.num_steps() - 1) + ", not " + std::to_string(step));
  }
  augment::TransitionSimulationConfig config;
  config.breadth_n = breadth;
  config.depth_m = depth;
  config.sigma = sigma;
  config.validity_check = validity_check;
  config.data_balancing = data_balancing;
  config.holding = holding;
  config.min_motion = min_motion;
  obs::ObservationConfig observation;
  observation.size_px = image_size;
  observation.extent_m = extent;
  const augment::TransitionSimulator simulator(config, demos.limits(), demos.workspace());
  const auto cloud = std::make_shared<const PointCloud>(state_cloud(e.observations[step], {}));
  Rng rng(seed);
  augment::SimulationCounts counts;
  augment::SimulatedStep simulated;
  std::vector<ObservationImage> images;
  {
    const py::gil_scoped_release release;
    simulated = simulator.simulate_with_clouds(e, step, cloud, rng, &counts);
    for (std::size_t i = 0; i < simulated.specs.size(); ++i)
      images.push_back(obs::project(*simulated.clouds[i], simulated.specs[i].robot, observation));
  }
  const std::vector<augment::SampleSpec>& specs = simulated.specs;
  py::list samples;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const augment::SampleSpec& spec = specs[i];
    const Pose& p = spec.robot.pose;
    py::dict d;
    d["origin"] = augment::origin_name(spec.origin);
    d["pose"] = py::array_t<double>(4, std::array<double, 4>{p.x, p.y, p.z, p.yaw}.data());
    d["opening"] = spec.robot.opening;
    d["holding"] = spec.robot.holding;
    d["action"] = py::array_t<float>(5, spec.action.data());
    d["image"] = image_array(images[i]);
    d["chain"] = spec.chain;
    d["depth"] = spec.depth;
    samples.append(d);
  }
  py::dict out;
  out["samples"] = samples;
  out["counts"] = py::dict(py::arg("expert") = counts.expert, py::arg("simulated") = counts.simulated,
                           py::arg("balanced") = counts.balanced, py::arg("rejected") = counts.rejected,
                           py::arg("rejected_workspace") = counts.rejected_workspace,
                           py::arg("rejected_collision") = counts.rejected_collision,
                           py::arg("rejected_holding") = counts.rejected_holding, py::arg("pauses") = counts.pauses);
  return out;
}

py::dict upgrade(const std::string& in, const std::string& out) {
  data::UpgradeResult result;
  with_file(in, [&] {
    py::gil_scoped_release no_gil;  // the child process runs no Python
    result = data::upgrade_demo_file(in, out);
  });
  return py::dict(py::arg("demos") = result.num_demos, py::arg("total_steps") = result.total_samples,
                  py::arg("had_checksum") = result.had_checksum, py::arg("written") = result.written);
}

}  // namespace

void bind_data(py::module_& m) {
  py::class_<PyDemoFile>(m, "DemoFile", R"doc(
A demonstration file (demos.h5, robomimic's layout), as `seil collect` writes it. An episode of
T actions has T + 1 observations. Episodes are read on demand; the last one read is kept.)doc")
      .def(py::init<std::string>(), py::arg("path"))
      .def("__len__", &PyDemoFile::size)
      .def("__getitem__", &PyDemoFile::episode, py::arg("index"))
      .def_property_readonly("path", &PyDemoFile::path)
      .def_property_readonly("task", &PyDemoFile::task, "The task the demonstrations are of.")
      .def_property_readonly("episodes", &PyDemoFile::size, "The number of episodes.")
      .def_property_readonly("steps", &PyDemoFile::steps, "Actions per episode (int64 array; reads every episode).")
      .def_property_readonly("header", &PyDemoFile::header,
                             "The file's attributes: env_args, episodes, total_steps, seeds, action_limits, and "
                             "checksum_verified (always True: a file without a checksum is refused; "
                             "seil.upgrade rewrites it).")
      .def("episode", &PyDemoFile::episode, py::arg("index"), R"doc(
Episode `index` as a dictionary: 'seed', 'success', 'actions' (T x 5 metric float64),
'actions_normalized' (T x 5 in [-1, 1], what a network learns), 'poses' (T+1 x 4: x, y, z,
yaw), 'opening' (T+1,), 'holding' (T+1,).)doc")
      .def("actions", &PyDemoFile::actions, py::arg("index"), "Episode `index`'s metric actions (T x 5).")
      .def("cloud", &PyDemoFile::cloud, py::arg("index"), py::arg("step"),
           "The fused world-frame cloud (N x 3 float32, metres) of one step, the robot removed.")
      .def("clouds", &PyDemoFile::clouds, py::arg("index"), "Every step's fused cloud of episode `index`.")
      .def("observation", &PyDemoFile::observation, py::arg("index"), py::arg("step"), py::arg("image_size") = 128,
           py::arg("extent") = 0.6, "One step's observation, as Environment.observation() gives it.");

  m.def("upgrade", &upgrade, py::arg("path"), py::arg("out"), R"doc(
`seil upgrade PATH OUT`: rewrites a demonstration file without seil's checksum (written by seil
before it checksummed files, or by another program), which DemoFile refuses, as OUT with one.
PATH is read in a child process, so that HDF5 crashing on a damaged file ends only the child
(ValueError naming PATH). OUT may be PATH. Returns {'demos', 'total_steps', 'had_checksum',
'written'}; 'written' is False when PATH had a checksum and OUT is PATH.)doc");

  m.def("transition_simulation", &transition_simulation, py::arg("demos"), py::arg("episode"), py::arg("step"),
        py::arg("breadth") = 4, py::arg("depth") = 1, py::arg("sigma") = 0.4, py::arg("seed") = 0,
        py::arg("validity_check") = true, py::arg("data_balancing") = true, py::arg("image_size") = 128,
        py::arg("extent") = 0.6, py::arg("holding") = true, py::arg("min_motion") = 0.2, R"doc(
Transition Simulation (Algorithm 1) of one expert transition (`step` of `episode` in the
DemoFile `demos`): the expert pair first, then breadth x depth simulated poses, each labelled
with the normalised action back onto the expert's path, or (data balancing) a copy of the expert
pair where a pose fails the validity check; a pause (every pose component below min_motion of
a full step, the gripper command unchanged) gets no simulated poses (min_motion=0: every step
does). sigma: the pose noise in normalised action units. Returns {'samples': [{'origin', 'pose', 'opening', 'holding', 'action', 'image', 'chain',
'depth'}], 'counts': {...}}; each image is projected from the step's cloud, with the held
object carried to the sample's pose where a simulated sample holds one (holding=True; False:
the paper's check, which refuses every step with an object in hand).)doc");
}

}  // namespace seil::python
