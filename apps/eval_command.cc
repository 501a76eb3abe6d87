#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/eval.h"

namespace seil::app {

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<jobs::EvalRunOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "evaluate a policy in closed loop");
  cmd->add_option("--checkpoint", o->checkpoint, "a checkpoint written by seil train");
  cmd->add_option("--policy", o->policy, "'random': uniformly random actions (a floor)");
  cmd->add_option("--task", o->task, "task, with --policy random");
  cmd->add_option("--server", o->server,
                  "ws://HOST:PORT of seil serve: the simulator acts as the robot, the policy runs in the server");
  cmd->add_option("--episodes", o->episodes, "episodes")->capture_default_str()->check(at_least(1));
  cmd->add_option("--seed", o->seed, "seed of the initial states")->capture_default_str()->check(seed_value());
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_flag("--video", o->video, "write an animated GIF per episode under OUT/videos");
  cmd->add_flag("--trace", o->trace,
                "write OUT/trace.csv: per step the gripper pose, opening and holding flag the policy saw, and its "
                "action (metres, radians, before clipping)");
  cmd->add_option("--max-steps", o->max_steps,
                  "each episode's step limit (0: the task's own; a measurement of the step budget)")
      ->capture_default_str()
      ->check(int_in(0, 100000));
  cmd->add_option("--device", o->device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--workers", o->workers, "episodes run in parallel threads (0: one per hardware thread)")
      ->capture_default_str()
      ->check(int_in(0, 1024));
  cmd->callback([o] { jobs::run_eval(*o); });
}

}  // namespace seil::app
