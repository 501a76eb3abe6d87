#pragma once
// One gradient step of a policy, as the trainer and the benchmarks run it: the input in the
// layout `precision` wants, forward and loss at that precision (the loss itself in fp32),
// backward, optimiser step.
#include <torch/torch.h>

#include <functional>
#include <string>
#include <utility>

#include "seil/nn/policy.h"
#include "seil/nn/precision.h"

namespace seil::nn {

// Returns the batch's loss (fp32, detached from the graph). With `shards` > 1 the batch is cut
// into that many equal parts, each part's forward and backward run in turn (activations of one
// part at a time), and the summed gradient divided by `shards` after `before_update`; the loss
// is the parts' mean. `before_update` runs between the backward passes and the optimiser's step
// (data parallelism sums the gradients over the ranks and divides by their number there).
torch::Tensor train_step(PolicyImpl& policy, torch::optim::Optimizer& optimizer, const torch::Tensor& images,
                         const torch::Tensor& actions, Precision precision,
                         const std::function<void()>& before_update = nullptr, int shards = 1);

// Recomputes the running statistics of every field norm of `policy` at its current weights:
// `batches` forward passes (training mode, no gradient, the loss's own path at `precision`)
// over batches from `next_batch`, averaged plainly. The weights do not change. Returns the
// number of norms recomputed (0 for a network without them, which is left as it was).
int recompute_norm_statistics(PolicyImpl& policy,
                              const std::function<std::pair<torch::Tensor, torch::Tensor>()>& next_batch, int batches,
                              Precision precision);

// Sets the learning rate of every parameter group (a schedule's step).
void set_lr(torch::optim::Optimizer& optimizer, double lr);

}  // namespace seil::nn
