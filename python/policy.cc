// seil.Policy: a trained checkpoint as a robot uses it (an observation in, a metric action out),
// and the network on a batch of images.
#include <torch/extension.h>

#include <memory>

#include "bindings.h"
#include "observation.h"
#include "seil/core/error.h"
#include "seil/eval/policy_runner.h"
#include "seil/nn/precision.h"
#include "seil/train/checkpoint.h"

namespace seil::python {
namespace {

class PyPolicy {
 public:
  PyPolicy(const std::string& checkpoint, const std::string& device) : path_(checkpoint), device_(torch::kCPU) {
    with_file(checkpoint, [&] {
      device_ = nn::usable_device(device, "Policy.load device");
      const py::gil_scoped_release release;
      loaded_ = train::load_checkpoint(checkpoint, device_);
    });
    loaded_.policy->eval();
    const train::TrainConfig& c = loaded_.meta.config;
    runner_ = std::make_unique<eval::PolicyRunner>(loaded_.policy, c.buffer.observation, c.buffer.fusion,
                                                   loaded_.meta.limits, device_, c.precision);
  }

  py::array_t<double> act(const py::dict& observation) const {
    for (const char* key : {"cloud", "pose"}) {
      if (!observation.contains(key)) throw Error(std::string("observation: no '") + key + "'");
    }
    const PointCloud cloud =
        cloud_of(observation["cloud"].cast<py::array_t<float, py::array::c_style | py::array::forcecast>>());
    const double opening = observation.contains("opening") ? observation["opening"].cast<double>() : 1.0;
    const bool holding = observation.contains("holding") && observation["holding"].cast<bool>();
    const RobotState robot = robot_of(observation["pose"], opening, holding);
    Action a;
    {
      const py::gil_scoped_release release;
      a = runner_->act(cloud, robot);
    }
    return action_array(a);
  }

  torch::Tensor actions(const torch::Tensor& images) const {
    const int n = loaded_.meta.config.buffer.observation.size_px;
    if (images.dim() != 4 || images.size(1) != 2 || images.size(2) != n || images.size(3) != n) {
      throw Error("images must be B x 2 x " + std::to_string(n) + " x " + std::to_string(n) + ", got " +
                  shape_of(images));
    }
    const py::gil_scoped_release release;
    torch::NoGradGuard no_grad;
    const nn::Precision precision = loaded_.meta.config.precision;
    const nn::PrecisionScope scope(precision, device_);
    const torch::Tensor x = nn::to_input_layout(images.to(device_, torch::kFloat32), precision);
    return loaded_.policy->act(x).to(torch::kCPU, torch::kFloat32).contiguous();
  }

  void begin_episode(std::uint64_t seed) const { runner_->begin_episode(seed); }

  const std::string& path() const { return path_; }
  const std::string& task() const { return loaded_.meta.task; }
  const std::string& method() const { return loaded_.meta.config.method; }
  int step() const { return loaded_.meta.step; }
  int image_size() const { return loaded_.meta.config.buffer.observation.size_px; }
  double extent() const { return loaded_.meta.config.buffer.observation.extent_m; }
  const std::vector<std::uint64_t>& demo_seeds() const { return loaded_.meta.demo_seeds; }
  py::object meta() const { return to_python(train::checkpoint_meta_json(loaded_.meta)); }
  py::object simulation() const { return to_python(loaded_.meta.simulation); }

 private:
  static std::string shape_of(const torch::Tensor& t) {
    std::string s;
    for (const int64_t d : t.sizes()) s += (s.empty() ? "" : " x ") + std::to_string(d);
    return s.empty() ? "a scalar" : s;
  }

  std::string path_;
  torch::Device device_;
  train::LoadedCheckpoint loaded_;
  std::unique_ptr<eval::PolicyRunner> runner_;
};

}  // namespace

void bind_policy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy", R"doc(
A trained policy (a checkpoint of `seil train` or seil.train()), as a robot uses it: act() maps
an observation (the fused cloud, the gripper pose, opening and holding flag) to a metric action,
through the same projection and network `seil eval` runs.)doc")
      .def_static(
          "load",
          [](const std::string& checkpoint, const std::string& device) {
            return std::make_unique<PyPolicy>(checkpoint, device);
          },
          py::arg("checkpoint"), py::arg("device") = "cpu", "Loads a checkpoint (best.ckpt or last.ckpt of a run).")
      .def("act", &PyPolicy::act, py::arg("observation"), R"doc(
The metric action (p_open, dx, dy, dz, dyaw) for an observation dictionary with 'cloud'
(N x 3, world frame), 'pose' (x, y, z, yaw), 'opening' and 'holding', as
Environment.observation() and DemoFile.observation() give it.)doc")
      .def("__call__", &PyPolicy::act, py::arg("observation"), "The same as act().")
      .def("actions", &PyPolicy::actions, py::arg("images"), R"doc(
The network's normalised actions (B x 5 in [-1, 1]) for a batch of images (B x 2 x S x S, as
TrainingBuffer.batch() gives them; S = image_size).)doc")
      .def("begin_episode", &PyPolicy::begin_episode, py::arg("seed"), R"doc(
Seeds the action sampling of a stochastic policy (implicit BC) for an episode, as `seil eval`
does with the episode's seed; explicit policies are deterministic and ignore it.)doc")
      .def_property_readonly("checkpoint", &PyPolicy::path)
      .def_property_readonly("task", &PyPolicy::task, "The task it was trained on.")
      .def_property_readonly("method", &PyPolicy::method)
      .def_property_readonly("step", &PyPolicy::step, "Gradient steps it was trained for.")
      .def_property_readonly("image_size", &PyPolicy::image_size, "The side of its input images, pixels.")
      .def_property_readonly("extent", &PyPolicy::extent, "The side of its input images, metres.")
      .def_property_readonly("demo_seeds", &PyPolicy::demo_seeds, "Initial-state seeds of its demonstrations.")
      .def_property_readonly("simulation", &PyPolicy::simulation,
                             "The simulation of its demonstrations (cameras, workspace, gripper).")
      .def_property_readonly("meta", &PyPolicy::meta, "Everything the checkpoint records but the weights.");
}

}  // namespace seil::python
