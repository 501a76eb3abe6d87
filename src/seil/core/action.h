#pragma once
// The action a = (p_open, dx, dy, dz, dyaw) and its one normalisation.
//
// Metric form: p_open in [0, 1] is the opening target (1 = fully open); dx, dy, dz are
// world-frame position deltas in metres, |d| <= limits.dpos_m; dyaw in radians,
// |dyaw| <= limits.drot_rad. Normalised form: every component in [-1, 1], the form the
// policy learns and predicts. normalize() and denormalize() are the only conversions.
#include <array>

namespace seil {

struct ActionLimits {
  double dpos_m = 0.02;
  double drot_rad = 0.39269908169872414;  // pi / 8
};

struct Action {
  double p_open = 1.0;
  double dx = 0.0;
  double dy = 0.0;
  double dz = 0.0;
  double dyaw = 0.0;
};

using NormalizedAction = std::array<float, 5>;  // (p_open, dx, dy, dz, dyaw) in [-1, 1]

// Clips each component to its range (per component, as the reference's expert does).
Action clip_action(const Action& a, const ActionLimits& limits);

NormalizedAction normalize(const Action& a, const ActionLimits& limits);
Action denormalize(const NormalizedAction& u, const ActionLimits& limits);

}  // namespace seil
