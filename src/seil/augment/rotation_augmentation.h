#pragma once
// SO(2) rotation augmentation about the gripper: the scene (image) and the action's
// (dx, dy) turn together by theta; p_open, dz and dyaw do not change. Rotating the world
// by +theta (counter-clockwise from above) maps image content with it, so theta = pi/2
// is exactly D4Element{1, false} (core/d4.h), and multiples of pi/2 are exact rot90s.
#include <cstdint>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/enum_names.h"
#include "seil/core/observation_image.h"

namespace seil::augment {

// What to do with a rotated (dx, dy) outside the [-1, 1] box (a diagonal expert move
// turned by 45 degrees, say).
enum class OutOfBoxRule : std::uint8_t {
  kScale,  // shrink the vector onto the box: keeps its direction (the default)
  kClip,   // clip each component (the reference, which turns the direction)
};
const std::vector<EnumName<OutOfBoxRule>>& enum_names(OutOfBoxRule);

struct RotationAugmentationConfig {
  bool enabled = true;
  int angles_per_sample = 64;    // K: fixed per-sample set of angles, drawn once, chosen at batch time
  bool include_identity = true;  // the unrotated sample is one more choice (the reference stores 1 + 64 copies)
  OutOfBoxRule out_of_box = OutOfBoxRule::kScale;
  bool reproject = false;  // rotate the point cloud and re-project instead of resampling the image
};

// Angle k of a sample's fixed set, uniform in [0, 2 pi), a pure function of (seed, k).
double sample_angle(std::uint64_t sample_seed, int k);

// The action seen in the world rotated by theta. `left_box` reports whether the rotated
// (dx, dy) left [-1, 1]^2 before the rule was applied.
NormalizedAction rotate_action(const NormalizedAction& a, double theta, OutOfBoxRule rule, bool* left_box = nullptr);

// The image of the world rotated by theta about the gripper: bilinear resampling, edge
// pixels extended outward; exact rot90 when theta is a multiple of pi/2. The holding
// channel is copied.
ObservationImage rotate_image(const ObservationImage& image, double theta);
// The same depth values written to `out` (size * size floats), for batch assembly.
void rotate_image_into(const ObservationImage& image, double theta, float* out);

// theta as a number of quarter turns, or -1 if it is not one (to within 1e-12 rad).
int quarter_turns(double theta);

}  // namespace seil::augment
