#include "seil/tasks/rollout.h"

#include <memory>

namespace seil::tasks {

namespace {

Observation observe(const sim::Simulation& sim, bool capture) {
  return capture ? sim.observe() : Observation{sim.robot_state(), {}, sim.state()};
}

}  // namespace

Episode rollout(Environment& env, std::uint64_t seed, const PolicyFn& policy, const RolloutOptions& options) {
  Episode episode;
  episode.seed = seed;
  env.reset(seed);
  if (options.on_step) options.on_step(env.sim());
  Observation obs = observe(env.sim(), options.capture);
  while (true) {
    const Action action = policy(obs);
    const StepOutcome outcome = env.step(action);
    if (options.on_step) options.on_step(env.sim());
    Observation next = observe(env.sim(), options.capture);
    if (options.record_observations) episode.observations.push_back(std::move(obs));
    episode.actions.push_back(clip_action(action, env.sim().config().limits));
    obs = std::move(next);
    if (outcome.done) {
      episode.success = outcome.success;
      break;
    }
  }
  if (options.record_observations) episode.observations.push_back(std::move(obs));
  return episode;
}

Episode expert_episode(Environment& env, std::uint64_t seed, const RolloutOptions& options) {
  std::shared_ptr<Expert> expert = env.task().make_expert();
  const sim::Simulation& sim = env.sim();
  return rollout(
      env, seed, [expert, &sim](const Observation&) { return expert->act(sim); }, options);
}

PolicyFn random_policy(std::uint64_t seed, const ActionLimits& limits) {
  auto rng = std::make_shared<Rng>(seed);
  return [rng, limits](const Observation&) {
    NormalizedAction u;
    for (float& v : u) v = static_cast<float>(rng->uniform(-1.0, 1.0));
    return denormalize(u, limits);
  };
}

}  // namespace seil::tasks
