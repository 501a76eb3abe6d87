// Does a policy's fit of a fixed batch collapse? (docs/results.md, "the training collapse")
//
// For each torch seed: the cpu protocol's policy (the method's architecture, n_hidden 16,
// 64 x 64) fits one fixed batch drawn from the cpu protocol's training buffer of a
// demonstration file (Transition Simulation and rotation augmentation as the trainer builds
// it) with Adam at the protocol's lr, once per head output. A fit has collapsed when its last
// loss is above half its first although its best was below: it had fitted, then lost it.
// Also counted at the end: outputs on the wrong side of a +-1 label in the flat part
// (|action| > 0.99 with the opposite sign), which no MSE gradient through tanh brings back.
// The learning rate follows the trainer's schedule (learning_rate_at: --warmup, and StepLR
// for a method that has one, such as implicit_bc).
//
// Run: ./build/experiments/probes/seil_collapse_probe --data DEMOS.h5 [--seeds 8] [--batch 8] [--steps 400]
//      [--method seil] [--precision fp32] [--threads 2] [--lr 0.001] [--warmup 0]
//      [--init-only]
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "seil/core/rng.h"
#include "seil/data/demo_file.h"
#include "seil/data/training_buffer.h"
#include "seil/nn/equivariant_policy.h"
#include "seil/nn/precision.h"
#include "seil/nn/train_step.h"
#include "seil/sim/config_json.h"
#include "seil/train/train_config.h"

namespace seil {
namespace {

struct Options {
  bool init_only = false;  // only count each stage's live fields at initialisation
  std::string data, method = "seil", precision = "fp32";
  int seeds = 8, batch = 8, steps = 400, threads = 2;
  double lr = 0;   // 0: the protocol's
  int warmup = 0;  // steps of linear learning-rate warm-up from lr / warmup
};

struct Fit {
  double first = 0, best = 0, last = 0;
  int wrong_side = 0;  // saturated outputs of the opposite sign to a +-1 label, at the end
  double spread = 0;   // the actions' standard deviation over the batch, mean of the 5: near 0
                       // when the trunk's features have died and only the bias answers
};

Fit fit(const train::TrainConfig& c, const torch::Tensor& x, const torch::Tensor& y, int steps) {
  auto policy = nn::make_policy(c.policy);
  policy->train();
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
  Fit f;
  for (int i = 0; i < steps; ++i) {
    nn::set_lr(adam, train::learning_rate_at(c, i));  // the trainer's schedule
    const double loss = nn::train_step(*policy, adam, x, y, c.precision).item<double>();
    if (i == 0) f.first = f.best = loss;
    f.best = std::min(f.best, loss);
    f.last = loss;
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor a = policy->act(x);
  f.wrong_side = ((y.abs() > 0.5) & (a.abs() > 0.99) & (a * y < 0)).sum().item<int>();
  f.spread = a.std(0).mean().item<double>();
  return f;
}

// For the equivariant policy the trainer would build with this torch seed: per stage, the
// fields with a positive output anywhere on the batch. A stage with none is dead for good
// (ReLU without bias: no gradient reaches it), and the policy's output is constant.
std::vector<int> live_fields_at_init(const train::TrainConfig& c, const torch::Tensor& x, int seed) {
  nn::EquivariantPolicyOptions o;
  o.input_size = c.policy.input_size;
  o.n_hidden = c.policy.n_hidden;
  o.dihedral = c.policy.dihedral;
  o.first_pool = c.policy.first_pool;
  torch::manual_seed(seed);  // as the trainer seeds make_policy, whose first draws are these
  nn::EquivariantPolicy net(o);
  torch::NoGradGuard no_grad;
  std::vector<int> live;
  const int64_t n = net->group().order();
  net->features(x, [&live, n](std::size_t, const torch::Tensor& h) {
    const torch::Tensor per_field = h.view({h.size(0), h.size(1) / n, n, h.size(2), h.size(3)}).amax({0, 2, 3, 4});
    live.push_back((per_field > 0).sum().item<int>());
  });
  return live;
}

int run(const Options& o) {
  torch::set_num_threads(o.threads);
  nn::set_flush_denormal_on_all_threads(true);
  train::TrainConfig c = train::make_train_config(o.method, "cpu");
  c.precision = parse_enum<nn::Precision>(o.precision, "--precision");
  if (o.lr > 0) c.lr = o.lr;
  c.lr_warmup = o.warmup;
  ActionLimits limits;
  data::read_demo(o.data, 0, &limits);
  const sim::SimulationConfig sim = sim::simulation_config_of_env_args(data::read_demo_header(o.data).env_args, o.data);
  const data::TrainingBuffer buffer(data::read_demos(o.data), c.buffer, limits, sim.workspace);
  std::printf("%s: %zu buffer samples, batch %d, %d steps, %s %s, lr %g, warm-up %d\n", o.data.c_str(), buffer.size(),
              o.batch, o.steps, o.method.c_str(), o.precision.c_str(), c.lr, o.warmup);
  if (o.init_only) {
    Rng rng(derive_seed(1000, 7));
    data::Batch batch = buffer.batch(o.batch, rng);
    const int64_t s = c.policy.input_size;
    const torch::Tensor x = torch::from_blob(batch.images.data(), {o.batch, 2, s, s}).clone();
    std::printf("seed  live fields per stage (of");
    const nn::EquivariantPolicyOptions layout{static_cast<int>(s), 2, c.policy.n_hidden, c.policy.dihedral,
                                              c.policy.first_pool};
    for (const auto& st : nn::equivariant_layout(layout)) std::printf(" %lld", static_cast<long long>(st.out_fields));
    std::printf(")\n");
    int dead = 0;
    for (int seed = 0; seed < o.seeds; ++seed) {
      const std::vector<int> live = live_fields_at_init(c, x, seed);
      std::printf("%4d ", seed);
      for (int l : live) std::printf(" %d", l);
      const bool any_dead = std::find(live.begin(), live.end(), 0) != live.end();
      dead += any_dead;
      std::printf("%s\n", any_dead ? "  dead" : "");
    }
    std::printf("dead at initialisation: %d of %d seeds\n", dead, o.seeds);
    return 0;
  }
  std::printf("seed  output  first    best     last     wrong-side  spread  collapsed\n");
  int collapsed[2] = {0, 0};
  const nn::HeadOutput outputs[2] = {nn::HeadOutput::kTanh, nn::HeadOutput::kLinear};
  for (int seed = 0; seed < o.seeds; ++seed) {
    Rng rng(derive_seed(1000 + seed, 7));
    data::Batch batch = buffer.batch(o.batch, rng);
    const int64_t s = c.policy.input_size;
    const torch::Tensor x = torch::from_blob(batch.images.data(), {o.batch, 2, s, s}).clone();
    const torch::Tensor y = torch::from_blob(batch.actions.data(), {o.batch, 5}).clone();
    for (int k = 0; k < 2; ++k) {
      c.policy.output = outputs[k];
      torch::manual_seed(seed);
      const Fit f = fit(c, x, y, o.steps);
      const bool lost = f.best < 0.5 * f.first && f.last > 0.5 * f.first;
      collapsed[k] += lost;
      std::printf("%4d  %-6s  %.4f   %.4f   %.4f   %10d  %.4f  %s\n", seed, name_of(outputs[k]), f.first, f.best,
                  f.last, f.wrong_side, f.spread, lost ? "yes" : "no");
      std::fflush(stdout);
    }
  }
  std::printf("collapsed: tanh %d of %d seeds, linear %d of %d\n", collapsed[0], o.seeds, collapsed[1], o.seeds);
  return 0;
}

}  // namespace
}  // namespace seil

int main(int argc, char** argv) {
  seil::Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--data")
        o.data = value();
      else if (a == "--init-only")
        o.init_only = true;
      else if (a == "--method")
        o.method = value();
      else if (a == "--precision")
        o.precision = value();
      else if (a == "--seeds")
        o.seeds = std::stoi(value());
      else if (a == "--batch")
        o.batch = std::stoi(value());
      else if (a == "--steps")
        o.steps = std::stoi(value());
      else if (a == "--threads")
        o.threads = std::stoi(value());
      else if (a == "--lr")
        o.lr = std::stod(value());
      else if (a == "--warmup")
        o.warmup = std::stoi(value());
      else
        throw std::invalid_argument("unknown argument " + a);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "seil_collapse_probe: %s\n", e.what());
      return 2;
    }
  }
  if (o.data.empty() || o.seeds < 1 || o.batch < 1 || o.steps < 1 || o.warmup < 0) {
    std::fprintf(stderr,
                 "usage: seil_collapse_probe --data DEMOS.h5 [--seeds N] [--batch N] [--steps N] "
                 "[--method seil|equi_bc|cnn_bc|cnn_bc_ts] [--precision fp32|bf16] [--threads N] [--lr X] "
                 "[--warmup N] [--init-only]\n");
    return 2;
  }
  try {
    return seil::run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seil_collapse_probe: %s\n", e.what());
    return 1;
  }
}
