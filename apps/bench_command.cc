#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/jobs/bench.h"

namespace seil::app {

void add_bench_command(CLI::App& app) {
  auto o = std::make_shared<jobs::BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "time every stage of the pipeline against the reference's figures");
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_option("--device", o->device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads of the training steps and inference")
      ->capture_default_str()
      ->check(int_in(1, 1024));
  cmd->add_option("--precision", o->precision, "bf16 or fp32: the paper-protocol networks' precision")
      ->capture_default_str();
  cmd->add_flag("--quick", o->quick, "a seconds-long subset at reduced sizes (checks that it works, no figures)");
  cmd->callback([o] { jobs::run_bench(*o); });
}

}  // namespace seil::app
