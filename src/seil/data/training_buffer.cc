#include "seil/data/training_buffer.h"

#include <cmath>
#include <memory>

#include "seil/core/error.h"

namespace seil::data {
namespace {

PointCloud rotated_about(const PointCloud& cloud, const Pose& pivot, double theta) {
  PointCloud out = cloud;
  const double c = std::cos(theta), s = std::sin(theta);
  for (auto& p : out.p_W) {
    const double dx = p.x() - pivot.x, dy = p.y() - pivot.y;
    p.x() = static_cast<float>(pivot.x + c * dx - s * dy);
    p.y() = static_cast<float>(pivot.y + s * dx + c * dy);
  }
  return out;
}

}  // namespace

TrainingBuffer::TrainingBuffer(const std::vector<Episode>& episodes, const BufferConfig& config,
                               const ActionLimits& limits, const Workspace& workspace)
    : config_(config) {
  if (config.rotation.enabled && config.rotation.angles_per_sample < 1) {
    throw Error("rotation augmentation: angles_per_sample must be at least 1");
  }
  const augment::TransitionSimulator simulator(config.ts, limits, workspace);
  Rng rng(derive_seed(config.seed, 0));
  Rng angle_seeds(derive_seed(config.seed, 1));
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const Episode& episode = episodes[e];
    if (episode.observations.size() != episode.num_steps() + 1) {
      throw Error("training buffer: episode " + std::to_string(e) + " needs one more observation than actions");
    }
    for (std::size_t t = 0; t < episode.num_steps(); ++t) {
      try {
        auto cloud = std::make_shared<const PointCloud>(state_cloud(episode.observations[t], config.fusion));
        augment::SimulatedStep step;
        if (config.transition_simulation && episode.success) {
          step = simulator.simulate_with_clouds(episode, t, cloud, rng, &counts_);
        } else {
          step.specs.push_back(augment::SampleSpec{static_cast<int>(t), episode.observations[t].robot,
                                                   normalize(clip_action(episode.actions[t], limits), limits),
                                                   augment::SampleOrigin::kExpert});
          step.clouds.push_back(cloud);
          ++counts_.expert;
        }
        for (std::size_t i = 0; i < step.specs.size(); ++i) {
          const augment::SampleSpec& spec = step.specs[i];
          const std::shared_ptr<const PointCloud>& seen = step.clouds[i];
          TrainingSample sample;
          sample.image = obs::project(*seen, spec.robot, config.observation);
          sample.action = spec.action;
          sample.origin = spec.origin;
          sample.episode = static_cast<int>(e);
          sample.step = spec.step;
          sample.robot = spec.robot;
          sample.angle_seed = angle_seeds.next();
          samples_.push_back(std::move(sample));
          if (config.rotation.enabled && config.rotation.reproject) clouds_.push_back(seen);
        }
      } catch (const Error& error) {
        // A pose far from the scene is finite, so the file reader keeps it; say where it is.
        throw Error("demo_" + std::to_string(e) + " step " + std::to_string(t) + ": " + error.what());
      }
    }
  }
  if (samples_.empty()) throw Error("training buffer: the demonstrations hold no transition");
}

int TrainingBuffer::choices() const {
  if (!config_.rotation.enabled) return 1;
  return config_.rotation.angles_per_sample + (config_.rotation.include_identity ? 1 : 0);
}

double TrainingBuffer::angle(std::size_t i, int choice) const {
  if (!config_.rotation.enabled) return 0.0;
  if (config_.rotation.include_identity) {
    if (choice == 0) return 0.0;
    --choice;
  }
  return augment::sample_angle(samples_.at(i).angle_seed, choice);
}

TrainingSample TrainingBuffer::augmented(std::size_t i, int choice, bool* out_of_box) const {
  const TrainingSample& base = samples_.at(i);
  const double theta = angle(i, choice);
  if (out_of_box) *out_of_box = false;
  if (theta == 0.0) return base;
  TrainingSample out = base;
  out.action = augment::rotate_action(base.action, theta, config_.rotation.out_of_box, out_of_box);
  out.robot.pose.yaw += theta;
  if (config_.rotation.reproject) {
    out.image = obs::project(rotated_about(*clouds_.at(i), base.robot.pose, theta), out.robot, config_.observation);
  } else {
    out.image = augment::rotate_image(base.image, theta);
  }
  return out;
}

Batch TrainingBuffer::batch(int batch_size, Rng& rng) const {
  Batch b;
  fill_batch(&b, batch_size, rng);
  return b;
}

void TrainingBuffer::fill_batch(Batch* b, int batch_size, Rng& rng, int begin, int end) const {
  if (batch_size <= 0) throw Error("batch size must be positive, got " + std::to_string(batch_size));
  if (begin < 0 || end > batch_size || begin >= end) {
    throw Error("batch rows [" + std::to_string(begin) + ", " + std::to_string(end) + ") of " +
                std::to_string(batch_size) + ": not a range of the batch");
  }
  const int rows = end - begin;
  b->size = rows;
  b->height = b->width = config_.observation.size_px;
  const std::size_t plane = static_cast<std::size_t>(b->height) * b->width;
  b->images.resize(static_cast<std::size_t>(rows) * 2 * plane);
  b->actions.resize(static_cast<std::size_t>(rows) * 5);
  b->indices.resize(rows);
  b->angles.resize(rows);
  b->out_of_box = 0;
  for (int row = 0; row < batch_size; ++row) {
    const std::size_t i = rng.below(samples_.size());
    const int choice = static_cast<int>(rng.below(static_cast<std::uint64_t>(choices())));
    if (row < begin || row >= end) continue;
    const int k = row - begin;
    const TrainingSample& base = samples_[i];
    const double theta = angle(i, choice);
    float* image = b->images.data() + static_cast<std::size_t>(k) * 2 * plane;
    NormalizedAction action = base.action;
    if (theta == 0.0) {
      std::copy(base.image.depth_m.begin(), base.image.depth_m.end(), image);
    } else if (config_.rotation.reproject) {
      const TrainingSample turned = augmented(i, choice);
      std::copy(turned.image.depth_m.begin(), turned.image.depth_m.end(), image);
    } else {
      augment::rotate_image_into(base.image, theta, image);
    }
    if (theta != 0.0) {
      bool left = false;
      action = augment::rotate_action(base.action, theta, config_.rotation.out_of_box, &left);
      b->out_of_box += left;
    }
    std::fill(image + plane, image + 2 * plane, base.image.holding);
    std::copy(action.begin(), action.end(), b->actions.begin() + 5 * k);
    b->indices[k] = static_cast<int>(i);
    b->angles[k] = static_cast<float>(theta);
  }
}

std::size_t TrainingBuffer::memory_bytes() const {
  std::size_t bytes = samples_.capacity() * sizeof(TrainingSample);
  for (const auto& s : samples_) bytes += s.image.depth_m.capacity() * sizeof(float);
  const PointCloud* last = nullptr;
  for (const auto& c : clouds_) {
    if (c.get() == last) continue;
    last = c.get();
    bytes += c->p_W.capacity() * sizeof(Eigen::Vector3f) + c->segments.capacity();
  }
  return bytes;
}

}  // namespace seil::data
