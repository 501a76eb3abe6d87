// The seil command-line program: one thin function per sub-command (apps/commands.h).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>

#include "commands.h"
#include "seil/core/error.h"
#include "seil/core/interrupt.h"

int main(int argc, char** argv) {
  CLI::App app{"seil: sample-efficient equivariant imitation learning for robot manipulation"};
  app.require_subcommand(1);
  seil::app::add_collect_command(app);
  seil::app::add_import_command(app);
  seil::app::add_inspect_command(app);
  seil::app::add_upgrade_command(app);
  seil::app::add_train_command(app);
  seil::app::add_eval_command(app);
  seil::app::add_serve_command(app);
  seil::app::add_run_command(app);
  seil::app::add_experiment_command(app);
  seil::app::add_bench_command(app);
  seil::app::add_config_command(app);
  seil::app::add_teleop_command(app);
  spdlog::set_pattern("[%H:%M:%S] %v");
  seil::install_interrupt_handler();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const seil::Error& e) {
    std::fprintf(stderr, "seil: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "seil: error: out of memory (a size in the settings, the batch or the observation's, may be too "
                 "large for this machine)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seil: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
