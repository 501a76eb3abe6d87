#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/train.h"

namespace seil::app {

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<jobs::TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train a policy on demonstrations, evaluating as it goes");
  cmd->add_option("--data", o->data, "demonstration file (demos.h5)")->required();
  cmd->add_option("--method", o->method, name_list(train::method_names(), " or "))->capture_default_str();
  cmd->add_option("--protocol", o->protocol, name_list(train::protocol_names(), " or "))->capture_default_str();
  cmd->add_option("--config", o->config_file, "JSON file overriding any training setting");
  cmd->add_option("--out", o->out, "output folder (resumes from OUT/last.ckpt if present)")->required();
  cmd->add_option("--steps", o->steps, "gradient steps (default: the protocol's)")->check(at_least(1));
  cmd->add_option("--seed", o->seed, "seed of the network, the buffer and the batches")->check(seed_value());
  cmd->add_option("--demos", o->demos, "use only the first N demonstrations")->check(at_least(1));
  cmd->add_option("--eval-episodes", o->eval_episodes, "episodes per evaluation")->check(at_least(0));
  cmd->add_option("--eval-every", o->eval_every, "steps between evaluations")->check(at_least(1));
  cmd->add_flag("--no-rotation-aug", o->no_rotation_aug, "turn the SO(2) rotation augmentation off");
  cmd->add_option("--device", o->device, "cpu or cuda (default: the --config file's, else cpu)");
  cmd->add_option("--diagnose-every", o->diagnose_every,
                  "every N steps, append the equivariant trunk's and head's state to OUT/diagnostics.jsonl")
      ->check(at_least(1));
  cmd->add_option("--nproc", o->nproc,
                  "train one run over N processes here (data-parallel; a launcher's RANK/WORLD_SIZE work too)")
      ->check(int_in(1, 64));
  cmd->callback([o] { jobs::run_train(*o); });
}

}  // namespace seil::app
