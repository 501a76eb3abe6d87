#pragma once
// How closely a trained policy reproduces its demonstrations, one action dimension at a time:
// its action on each sample of a buffer, as stored (unrotated), against the sample's label.
// A run whose loss stalls can then be told apart: one dimension not learnt (its error near its
// labels' variance, the error of the best constant) or every dimension a little.
#include <array>
#include <string>

#include "seil/data/training_buffer.h"
#include "seil/nn/policy.h"
#include "seil/nn/precision.h"

namespace seil::eval {

struct DimensionFit {
  double mse = 0.0;             // mean squared error of the action, normalised units
  double label_variance = 0.0;  // the labels' variance: the mse of always acting their mean
  // 1 - mse / label_variance: 1 for a perfect fit, 0 for no better than a constant, below 0
  // for worse; NaN when every label is the same.
  double explained() const;
};

struct PolicyFit {
  int samples = 0;
  std::array<DimensionFit, 5> dims;  // p_open, dx, dy, dz, dyaw (the Action order)
  double mse() const;                // over the five: what the explicit policies' training loss measures
};

// The names of the five dimensions, as the tables print them.
const std::array<const char*, 5>& action_dimension_names();

// Acts on every sample of `buffer` in batches of `batch_size` at `precision` (nn/precision.h).
// The action is the one a robot would get (clipped to [-1, 1]); the implicit policy's is a
// draw of its sampler, so its fit varies from call to call unless nn::seed_sampling is set.
PolicyFit measure_policy_fit(nn::PolicyImpl& policy, const data::TrainingBuffer& buffer, const torch::Device& device,
                             nn::Precision precision, int batch_size = 256);

}  // namespace seil::eval
