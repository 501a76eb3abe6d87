#pragma once
// The sub-commands of the seil program. Each file apps/<name>_command.cc only declares its
// flags into an options struct and calls the one library function that does the work
// (src/seil/jobs/, src/seil/experiment/experiment_run.h).
#include <CLI/CLI.hpp>
#include <string>

namespace seil::app {

void add_collect_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_config_command(CLI::App& app);
void add_serve_command(CLI::App& app);
void add_teleop_command(CLI::App& app);
void add_upgrade_command(CLI::App& app);

// --record DIR and --sensor-model FILE, which collect and teleop share (sensors/simulated_recording.h).
void add_record_flags(CLI::App* cmd, std::string* record, std::string* sensor_model);

}  // namespace seil::app
