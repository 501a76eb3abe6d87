#pragma once
// Demonstrations -> training samples -> batches. Every expert transition of a successful
// episode is joined by its Transition Simulation samples (augment/transition_simulation.h),
// each rendered once by the projection from the real step's fused cloud; rotation
// augmentation is drawn at batch time from each sample's fixed set of K angles, so no
// rotated copy is stored. Seeded: the same episodes, config and seed give the same
// samples and the same batches.
#include <cstdint>
#include <memory>
#include <vector>

#include "seil/augment/rotation_augmentation.h"
#include "seil/augment/transition_simulation.h"
#include "seil/core/camera_frame.h"
#include "seil/core/episode.h"
#include "seil/core/observation_image.h"
#include "seil/core/rng.h"
#include "seil/obs/projection.h"

namespace seil::data {

struct BufferConfig {
  obs::ObservationConfig observation;
  FusionOptions fusion;
  bool transition_simulation = true;
  augment::TransitionSimulationConfig ts;
  augment::RotationAugmentationConfig rotation;
  std::uint64_t seed = 0;
};

struct TrainingSample {
  ObservationImage image;
  NormalizedAction action{};
  augment::SampleOrigin origin = augment::SampleOrigin::kExpert;
  int episode = 0;
  int step = 0;
  RobotState robot;              // the (possibly simulated) state the image shows
  std::uint64_t angle_seed = 0;  // its K augmentation angles are sample_angle(angle_seed, k)
};

// B x 2 x H x W images (channel 0 depth, channel 1 the holding flag) and B x 5 actions.
struct Batch {
  int size = 0, height = 0, width = 0;
  std::vector<float> images;
  std::vector<float> actions;
  std::vector<int> indices;   // which samples
  std::vector<float> angles;  // the rotation each got (radians)
  int out_of_box = 0;         // rotated (dx, dy) that left the box and were scaled or clipped
};

class TrainingBuffer {
 public:
  TrainingBuffer(const std::vector<Episode>& episodes, const BufferConfig& config, const ActionLimits& limits,
                 const Workspace& workspace = {});

  std::size_t size() const { return samples_.size(); }
  const TrainingSample& sample(std::size_t i) const { return samples_.at(i); }
  const augment::SimulationCounts& counts() const { return counts_; }
  const BufferConfig& config() const { return config_; }
  // Number of augmentation choices per sample: K angles, plus the unrotated one if included.
  int choices() const;
  // Sample i under choice c (0 <= c < choices()); with the identity included, c = 0 is it.
  double angle(std::size_t i, int choice) const;
  TrainingSample augmented(std::size_t i, int choice, bool* out_of_box = nullptr) const;
  // B samples drawn uniformly with replacement, each under a uniformly drawn choice.
  Batch batch(int batch_size, Rng& rng) const;
  // The same into an existing batch, reusing its memory (what a training loop calls).
  void fill_batch(Batch* batch, int batch_size, Rng& rng) const { fill_batch(batch, batch_size, rng, 0, batch_size); }
  // Rows [begin, end) of the batch of `batch_size` the stream gives: every row's random draws
  // are made and only these rows rendered (a data-parallel rank's shard of the global batch).
  void fill_batch(Batch* batch, int batch_size, Rng& rng, int begin, int end) const;
  // Bytes held by the samples (and kept clouds when re-projecting).
  std::size_t memory_bytes() const;

 private:
  BufferConfig config_;
  std::vector<TrainingSample> samples_;
  std::vector<std::shared_ptr<const PointCloud>> clouds_;  // per sample, only when re-projecting
  augment::SimulationCounts counts_;
};

}  // namespace seil::data
