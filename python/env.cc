// seil.make, seil.tasks, seil.Environment and seil.project: the simulated tasks in gymnasium's
// shape (reset / step returning dictionaries of numpy arrays).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>

#include "bindings.h"
#include "observation.h"
#include "seil/core/error.h"
#include "seil/core/rng.h"
#include "seil/obs/projection.h"
#include "seil/render/scene_renderer.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/environment.h"
#include "seil/tasks/registry.h"
#include "seil/viz/observation_picture.h"

namespace seil::python {
namespace {

// The rig: the reference's two cameras at a resolution, or cameras described as dictionaries
// with the keys of a run's config.json (simulation/cameras), missing keys taking the defaults.
sim::CameraRigConfig rig_of(const py::handle& cameras) {
  if (py::isinstance<py::int_>(cameras)) {
    const int resolution = cameras.cast<int>();
    if (resolution < 16 || resolution > 2048)
      throw Error("cameras must be in [16, 2048] pixels, got " + std::to_string(resolution));
    return sim::CameraRigConfig::reference(resolution);
  }
  sim::SimulationConfig one;
  one.rig.cameras = {sim::DepthCameraConfig{}};
  const nlohmann::json defaults = sim::simulation_config_json(one).at("cameras").at(0);
  nlohmann::json list = nlohmann::json::array();
  for (const nlohmann::json& camera : to_json(cameras)) {
    if (!camera.is_object()) throw Error("cameras: expected a resolution or a list of dictionaries");
    nlohmann::json merged = defaults;
    merged.update(camera);
    list.push_back(merged);
  }
  if (list.empty()) throw Error("cameras: the list is empty");
  return sim::simulation_config_from_json({{"cameras", list}}, "cameras").rig;
}

class PyEnvironment {
 public:
  PyEnvironment(const std::string& task, std::uint64_t seed, const py::handle& cameras, int image_size, double extent)
      : seed_(seed) {
    sim::SimulationConfig config;
    config.rig = rig_of(cameras);
    observation_.size_px = image_size;
    observation_.extent_m = extent;
    env_ = std::make_unique<tasks::Environment>(tasks::make_task(task), config);
  }

  py::tuple reset(std::optional<std::uint64_t> seed) {
    const std::uint64_t episode_seed = seed ? *seed : derive_seed(seed_, episodes_);
    ++episodes_;
    {
      const py::gil_scoped_release release;
      env_->reset(episode_seed);
      expert_ = env_->task().make_expert();
      observe();
    }
    done_ = false;
    py::dict info;
    info["seed"] = episode_seed;
    return py::make_tuple(observation(), info);
  }

  py::tuple step(const py::handle& action) {
    if (!expert_) throw Error("step before reset(): call reset() first");
    if (done_) throw Error("the episode is over: call reset() for the next one");
    const Action a = action_of(action);
    tasks::StepOutcome outcome;
    {
      const py::gil_scoped_release release;
      outcome = env_->step(a);
      observe();
    }
    done_ = outcome.done;
    py::dict info;
    info["success"] = outcome.success;
    info["clipped"] = outcome.clipped;
    info["steps"] = env_->steps();
    return py::make_tuple(observation(), outcome.success ? 1.0 : 0.0, outcome.success, outcome.done && !outcome.success,
                          info);
  }

  py::dict observation() const {
    if (!expert_) throw Error("no observation before reset(): call reset() first");
    return observation_dict(current_, cloud_, image_);
  }

  py::array_t<double> expert_action() {
    if (!expert_) throw Error("no expert before reset(): call reset() first");
    return action_array(expert_->act(env_->sim()));
  }

  py::array_t<std::uint8_t> render(int width, int height) {
    if (!renderer_ || renderer_->width() != width || renderer_->height() != height)
      renderer_ = std::make_unique<render::SceneRenderer>(env_->sim().model(), width, height);
    const RgbImage image = renderer_->render(env_->sim().data(), render::ViewPoint{});
    py::array_t<std::uint8_t> out({image.height, image.width, 3});
    std::memcpy(out.mutable_data(), image.rgb.data(), image.rgb.size());
    return out;
  }

  std::string task() const { return env_->task().name(); }
  int steps() const { return env_->steps(); }
  int max_steps() const { return env_->max_steps(); }
  py::dict action_limits() const {
    py::dict d;
    d["dpos_m"] = env_->sim().config().limits.dpos_m;
    d["drot_rad"] = env_->sim().config().limits.drot_rad;
    return d;
  }
  py::object simulation() const { return to_python(sim::simulation_config_json(env_->sim().config())); }
  obs::ObservationConfig observation_config() const { return observation_; }

 private:
  void observe() {
    current_ = env_->sim().observe();
    cloud_ = fuse_frames(current_.frames);
    image_ = obs::project(cloud_, current_.robot, observation_);
  }

  std::uint64_t seed_;
  std::uint64_t episodes_ = 0;
  obs::ObservationConfig observation_;
  std::unique_ptr<tasks::Environment> env_;
  std::unique_ptr<tasks::Expert> expert_;
  std::unique_ptr<render::SceneRenderer> renderer_;
  Observation current_;
  PointCloud cloud_;
  ObservationImage image_;
  bool done_ = false;
};

}  // namespace

void bind_env(py::module_& m) {
  m.def("tasks", &tasks::task_names, "The names of the tasks seil simulates.");

  py::class_<PyEnvironment>(m, "Environment", R"doc(
A simulated task: a floating two-finger gripper above a table, depth cameras whose fused cloud
is the state, and the task's state-based expert. Made by seil.make().

Actions are metric: (p_open, dx, dy, dz, dyaw), p_open in [0, 1] (1 = open), dx, dy, dz in
metres (at most action_limits['dpos_m'] each), dyaw in radians (at most 'drot_rad'); larger
values are clipped.)doc")
      .def("reset", &PyEnvironment::reset, py::arg("seed") = py::none(), R"doc(
Starts an episode from `seed` (default: the next seed derived from make()'s seed). Returns
(observation, info) as gymnasium does; info['seed'] is the episode's seed.)doc")
      .def("step", &PyEnvironment::step, py::arg("action"), R"doc(
Applies a metric action (5 numbers). Returns (observation, reward, terminated, truncated, info)
as gymnasium does: reward 1 on success, terminated on success, truncated at max_steps.)doc")
      .def("observation", &PyEnvironment::observation, R"doc(
The current observation as a dictionary of numpy arrays: 'depth' (cameras x H x W, metres,
float32; 0 = no return), 'segments' (cameras x H x W, uint8 labels), 'cloud' (N x 3, world
frame, metres, float32; the robot removed), 'cloud_segments' (N,), 'pose' (x, y, z, yaw of the
fingertip centre), 'opening' (measured open ratio in [0, 1]), 'holding' (bool) and 'image'
(2 x S x S float32: the policy's gripper-centred depth image and the holding plane).)doc")
      .def("expert_action", &PyEnvironment::expert_action, R"doc(
The task's expert action at the current state (metric, 5 numbers). The expert is closed-loop
and keeps its progress through the task: ask once per step.)doc")
      .def("render", &PyEnvironment::render, py::arg("width") = 320, py::arg("height") = 240,
           "A colour picture of the scene (height x width x 3, uint8), rendered offscreen.")
      .def_property_readonly("task", &PyEnvironment::task, "The task's name.")
      .def_property_readonly("steps", &PyEnvironment::steps, "Actions taken in this episode.")
      .def_property_readonly("max_steps", &PyEnvironment::max_steps, "The episode's step limit.")
      .def_property_readonly("action_limits", &PyEnvironment::action_limits,
                             "{'dpos_m', 'drot_rad'}: the largest move per step.")
      .def_property_readonly("simulation", &PyEnvironment::simulation,
                             "The simulation settings (cameras, workspace, limits, gripper control).");

  m.def(
      "make",
      [](const std::string& task, std::uint64_t seed, const py::object& cameras, int image_size, double extent) {
        return std::make_unique<PyEnvironment>(task, seed, cameras, image_size, extent);
      },
      py::arg("task"), py::arg("seed") = 0, py::arg("cameras") = 256, py::arg("image_size") = 128,
      py::arg("extent") = 0.6, R"doc(
An environment of `task` (one of seil.tasks()). `seed` seeds the episodes reset() draws when
given no seed. `cameras`: the resolution of the reference's two depth cameras, or a list of
dictionaries {'name', 'eye_W', 'target_W', 'up_W', 'fovy_deg', 'resolution', 'near_m', 'far_m'}
(missing keys take the defaults). `image_size` and `extent` (metres) shape observation()['image'].)doc");

  m.def(
      "project",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& cloud, const py::handle& pose,
         double opening, bool holding, int size, double extent) {
        obs::ObservationConfig config;
        config.size_px = size;
        config.extent_m = extent;
        const PointCloud points = cloud_of(cloud);
        const RobotState robot = robot_of(pose, opening, holding);
        ObservationImage image;
        {
          const py::gil_scoped_release release;
          image = obs::project(points, robot, config);
        }
        return image_array(image);
      },
      py::arg("cloud"), py::arg("pose"), py::arg("opening") = 1.0, py::arg("holding") = false, py::arg("size") = 128,
      py::arg("extent") = 0.6, R"doc(
The projection Pi: a world-frame cloud (N x 3, metres) and the gripper pose (x, y, z, yaw)
become the policy's image, 2 x size x size float32 (channel 0: z_gripper - z_point in metres,
fingers drawn at 0 at `opening`; channel 1: `holding` everywhere). The square is `extent`
metres wide, centred on the gripper, rows along world +x, columns along +y.)doc");

  m.def(
      "normalize",
      [](const py::handle& action, double dpos_m, double drot_rad) {
        const NormalizedAction u = normalize(action_of(action), ActionLimits{dpos_m, drot_rad});
        return py::array_t<float>(5, u.data());
      },
      py::arg("action"), py::arg("dpos_m") = ActionLimits{}.dpos_m, py::arg("drot_rad") = ActionLimits{}.drot_rad,
      "A metric action (p_open, dx, dy, dz, dyaw) in the network's form, every component in [-1, 1].");
  m.def(
      "denormalize",
      [](const py::handle& action, double dpos_m, double drot_rad) {
        const Action a = action_of(action);
        const NormalizedAction u{static_cast<float>(a.p_open), static_cast<float>(a.dx), static_cast<float>(a.dy),
                                 static_cast<float>(a.dz), static_cast<float>(a.dyaw)};
        return action_array(denormalize(u, ActionLimits{dpos_m, drot_rad}));
      },
      py::arg("action"), py::arg("dpos_m") = ActionLimits{}.dpos_m, py::arg("drot_rad") = ActionLimits{}.drot_rad,
      "A network's action (5 numbers in [-1, 1]) in metric form, as the environment takes it.");

  m.def(
      "picture",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& image, const py::object& action,
         int scale, std::optional<double> max_depth) {
        if (image.ndim() != 3 || image.shape(0) != 2 || image.shape(1) != image.shape(2))
          throw Error("image must be 2 x S x S, as seil.project() gives it");
        ObservationImage o;
        o.size = static_cast<int>(image.shape(1));
        const std::size_t plane = static_cast<std::size_t>(o.size) * o.size;
        o.depth_m.assign(image.data(), image.data() + plane);
        o.holding = image.data()[plane];
        const float top =
            max_depth ? static_cast<float>(*max_depth) : *std::max_element(o.depth_m.begin(), o.depth_m.end());
        RgbImage picture = viz::observation_picture(o, scale, top);
        if (!action.is_none()) {
          const Action a = action_of(action);  // five numbers, here normalised
          viz::draw_action(
              &picture,
              NormalizedAction{static_cast<float>(a.p_open), static_cast<float>(a.dx), static_cast<float>(a.dy),
                               static_cast<float>(a.dz), static_cast<float>(a.dyaw)},
              o.holding > 0.5f);
        }
        py::array_t<std::uint8_t> out({picture.height, picture.width, 3});
        std::memcpy(out.mutable_data(), picture.rgb.data(), picture.rgb.size());
        return out;
      },
      py::arg("image"), py::arg("action") = py::none(), py::arg("scale") = 3, py::arg("max_depth") = py::none(),
      R"doc(
The picture `seil inspect` draws of an observation image (height x width x 3 uint8): depth as a
colour map over [0, max_depth] metres (default: the image's deepest point), `scale` screen
pixels per image pixel, and a normalised action (5 numbers in [-1, 1]) drawn as an arrow.)doc");
}

}  // namespace seil::python
