#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/main_job.h"
#include "seil/train/train_config.h"

namespace seil::app {

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<jobs::RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "the main job: collect, train SEIL, evaluate (embedded defaults)");
  cmd->add_option("--task", o->task, "task")->capture_default_str();
  cmd->add_option("--method", o->method, name_list(train::method_names(), " or "))->capture_default_str();
  cmd->add_option("--protocol", o->protocol, name_list(train::protocol_names(), " or "))->capture_default_str();
  cmd->add_option("--demos", o->demos, "expert demonstrations")->capture_default_str()->check(at_least(1));
  cmd->add_option("--eval-episodes", o->eval_episodes, "final evaluation episodes")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--seed", o->seed, "seed")->capture_default_str()->check(seed_value());
  cmd->add_option("--steps", o->steps, "gradient steps (default: the protocol's)")->check(at_least(1));
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->callback([o] { jobs::run_main_job(*o); });
}

}  // namespace seil::app
