// seil.TrainingBuffer: TS-augmented batches as torch tensors over the memory the C++ buffer
// filled (no copy), drawn from the stream a `seil train` run of the same seed trains on.
#include <pybind11/numpy.h>
#include <torch/extension.h>

#include <chrono>
#include <memory>
#include <mutex>

#include "bindings.h"
#include "seil/core/error.h"
#include "seil/data/demo_file.h"
#include "seil/data/training_buffer.h"
#include "seil/sim/config_json.h"
#include "seil/train/train_config.h"

namespace seil::python {
namespace {

// Batches whose tensors Python has dropped, for the next batch to fill again: a fresh 16 MB
// allocation per batch would cost page faults every time (platform-facts.md).
class BatchPool {
 public:
  std::unique_ptr<data::Batch> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<data::Batch>();
    std::unique_ptr<data::Batch> b = std::move(free_.back());
    free_.pop_back();
    return b;
  }
  void give(data::Batch* b) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < kKept) {
      free_.emplace_back(b);
    } else {
      delete b;
    }
  }

 private:
  static constexpr std::size_t kKept = 8;
  std::mutex mutex_;
  std::vector<std::unique_ptr<data::Batch>> free_;
};

// The settings of a `seil train --method M --protocol P --seed S [--config]` run.
train::TrainConfig buffer_train_config(const std::string& method, const std::string& protocol, std::uint64_t seed,
                                       const py::object& config) {
  train::TrainConfig c = train::make_train_config(method, protocol);
  if (!config.is_none()) c = train::train_config_from_json(to_json(config), c, "config");
  c.seed = seed;
  train::check_train_config(c, "TrainingBuffer");
  return c;
}

// The trainer's batch stream of a run seeded `seed` (train/trainer.cc).
Rng trainer_batch_stream(std::uint64_t seed) { return Rng(derive_seed(seed, 7)); }

struct DemoInputs {
  std::vector<Episode> episodes;
  ActionLimits limits;
  Workspace workspace;
};

// The first `demos` demonstrations of the file (0: all), with what the buffer needs of its header.
DemoInputs read_inputs(const std::string& path, int demos) {
  if (demos < 0) throw Error("demos must be 0 (all) or positive, got " + std::to_string(demos));
  data::DemoFileHeader header;
  with_file(path, [&] { header = data::read_demo_header(path); });
  DemoInputs in;
  {
    const py::gil_scoped_release release;
    in.episodes = data::read_demos(path);
  }
  if (demos > static_cast<int>(in.episodes.size())) {
    throw Error(path + ": demos " + std::to_string(demos) + " but the file holds " +
                std::to_string(in.episodes.size()) + " demonstrations");
  }
  if (demos > 0) in.episodes.resize(demos);
  in.limits = header.limits;
  in.workspace = sim::simulation_config_of_env_args(header.env_args, path).workspace;
  return in;
}

class PyTrainingBuffer {
 public:
  PyTrainingBuffer(const std::string& path, const std::string& method, const std::string& protocol, int demos,
                   std::uint64_t seed, const py::object& config)
      : config_(buffer_train_config(method, protocol, seed, config)),
        batch_rng_(trainer_batch_stream(config_.seed)),
        pool_(std::make_shared<BatchPool>()) {
    DemoInputs in = read_inputs(path, demos);
    const py::gil_scoped_release release;
    buffer_ = std::make_unique<data::TrainingBuffer>(in.episodes, config_.buffer, in.limits, in.workspace);
    demos_ = static_cast<int>(in.episodes.size());
  }

  py::tuple batch(std::optional<int> size) {
    const int b = size ? *size : config_.batch_size;
    data::Batch* filled = pool_->take().release();
    try {
      const py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      buffer_->fill_batch(filled, b, batch_rng_);
    } catch (...) {
      pool_->give(filled);
      throw;
    }
    // The two tensors share the batch; the last one freed hands it back to the pool.
    std::shared_ptr<data::Batch> owner(filled, [pool = pool_](data::Batch* p) { pool->give(p); });
    auto release = [owner](void*) mutable { owner.reset(); };
    const torch::Tensor images = torch::from_blob(owner->images.data(), {owner->size, 2, owner->height, owner->width},
                                                  release, torch::TensorOptions().dtype(torch::kFloat32));
    const torch::Tensor actions = torch::from_blob(owner->actions.data(), {owner->size, 5}, release,
                                                   torch::TensorOptions().dtype(torch::kFloat32));
    return py::make_tuple(images, actions);
  }

  // Seconds per batch of `count` batches filled in C++ alone into one reused Batch (as `seil
  // bench` times batch_ms), from a copy of the stream: the yardstick of batch()'s overhead.
  double cpp_batch_seconds(int size, int count) const {
    const py::gil_scoped_release release;
    Rng rng = batch_rng_;
    data::Batch b;
    buffer_->fill_batch(&b, size, rng);  // the first call allocates
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < count; ++k) buffer_->fill_batch(&b, size, rng);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / count;
  }

  std::size_t size() const { return buffer_->size(); }
  int demos() const { return demos_; }
  int image_size() const { return config_.buffer.observation.size_px; }
  int batch_size() const { return config_.batch_size; }
  int choices() const { return buffer_->choices(); }
  py::dict counts() const {
    const augment::SimulationCounts& c = buffer_->counts();
    py::dict d;
    d["expert"] = c.expert;
    d["simulated"] = c.simulated;
    d["balanced"] = c.balanced;
    d["rejected"] = c.rejected;
    d["pauses"] = c.pauses;
    return d;
  }
  py::object config() const { return to_python(seil::train::to_json(config_)); }
  std::size_t memory_bytes() const { return buffer_->memory_bytes(); }

 private:
  train::TrainConfig config_;
  std::unique_ptr<data::TrainingBuffer> buffer_;
  int demos_ = 0;
  std::mutex mutex_;  // the batch stream, for batches asked from several Python threads
  Rng batch_rng_;
  std::shared_ptr<BatchPool> pool_;
};

}  // namespace

void bind_buffer(py::module_& m) {
  py::class_<PyTrainingBuffer>(m, "TrainingBuffer", R"doc(
The training data of a method: every expert transition of the demonstrations plus its
Transition Simulation samples (for the methods that use TS), each rendered once; batches draw
samples uniformly and a rotation of each from its fixed set of angles, exactly as `seil train`
does. With the same file, method, protocol, demos and seed, batch() returns the batches a
`seil train --seed SEED` run trains on, in order.)doc")
      .def(
          py::init<const std::string&, const std::string&, const std::string&, int, std::uint64_t, const py::object&>(),
          py::arg("path"), py::arg("method") = "seil", py::arg("protocol") = "cpu", py::arg("demos") = 0,
          py::arg("seed") = 0, py::arg("config") = py::none(), R"doc(
path: a demonstration file; method: one of seil's methods ('seil', 'cnn_bc_ts' add TS samples;
'cnn_bc', 'equi_bc', 'implicit_bc' do not); protocol: 'cpu' (64 x 64 images) or 'paper'
(128 x 128); demos: use the first N demonstrations (0: all); config: a dictionary of settings
in the shape of a run's config.json, overriding the method's and protocol's.)doc")
      .def("batch", &PyTrainingBuffer::batch, py::arg("size") = py::none(), R"doc(
(images, actions): B x 2 x H x W float32 (depth in metres and the holding plane) and B x 5
normalised actions (p_open, dx, dy, dz, dyaw in [-1, 1]), rotation augmentation applied. The
tensors are the memory the C++ buffer filled. size defaults to the method's batch size.)doc")
      .def("_cpp_batch_seconds", &PyTrainingBuffer::cpp_batch_seconds, py::arg("size"), py::arg("count"))
      .def("__len__", &PyTrainingBuffer::size, "The number of samples (expert and simulated).")
      .def_property_readonly("demos", &PyTrainingBuffer::demos, "Demonstrations the samples come from.")
      .def_property_readonly("image_size", &PyTrainingBuffer::image_size, "H = W of the images.")
      .def_property_readonly("batch_size", &PyTrainingBuffer::batch_size, "The method's batch size.")
      .def_property_readonly("choices", &PyTrainingBuffer::choices, "Rotations each sample is drawn under.")
      .def_property_readonly(
          "counts", &PyTrainingBuffer::counts,
          "Samples by origin: expert, simulated, balanced, rejected; and pauses, the expert steps TS left alone.")
      .def_property_readonly("config", &PyTrainingBuffer::config, "Every training setting, as config.json has them.")
      .def_property_readonly("memory_bytes", &PyTrainingBuffer::memory_bytes, "Bytes the samples hold.");

  // The batches of a buffer built without the bindings' pool and tensors: what the trainer's own
  // loop draws (TrainingBuffer::batch), as copies, for the tests to compare with.
  m.def(
      "_reference_batches",
      [](const std::string& path, const std::string& method, const std::string& protocol, int demos, std::uint64_t seed,
         int size, int count) {
        const train::TrainConfig c = buffer_train_config(method, protocol, seed, py::none());
        const DemoInputs in = read_inputs(path, demos);
        const data::TrainingBuffer buffer(in.episodes, c.buffer, in.limits, in.workspace);
        Rng rng = trainer_batch_stream(c.seed);
        py::list out;
        for (int k = 0; k < count; ++k) {
          const data::Batch b = buffer.batch(size, rng);
          py::array_t<float> images({b.size, 2, b.height, b.width});
          py::array_t<float> actions({b.size, 5});
          std::copy(b.images.begin(), b.images.end(), images.mutable_data());
          std::copy(b.actions.begin(), b.actions.end(), actions.mutable_data());
          out.append(py::make_tuple(images, actions));
        }
        return out;
      },
      py::arg("path"), py::arg("method"), py::arg("protocol"), py::arg("demos"), py::arg("seed"), py::arg("size"),
      py::arg("count"));

  m.def(
      "_fill", [](torch::Tensor t, double value) { t.fill_(value); }, py::arg("tensor"), py::arg("value"),
      "Fills a tensor in place from C++ (checks that tensors cross without copies).");
}

}  // namespace seil::python
