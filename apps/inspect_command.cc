#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.h"
#include "flag_checks.h"
#include "seil/core/error.h"
#include "seil/jobs/inspect.h"

namespace seil::app {

void add_inspect_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto step = std::make_shared<jobs::InspectStepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "summarise a demonstration file, draw one step's training samples (--out), or measure a checkpoint's fit "
      "on its demonstrations (--checkpoint)");
  cmd->add_option("file", *file, "demonstration file (demos.h5) to summarise");
  cmd->add_option("--data", step->data, "demonstration file whose step to draw");
  cmd->add_option("--episode", step->episode, "demonstration index")->capture_default_str()->check(at_least(0));
  cmd->add_option("--step", step->step, "step index within the demonstration")
      ->capture_default_str()
      ->check(at_least(0));
  cmd->add_option("--out", step->out, "folder for the pictures");
  cmd->add_option("--seed", step->seed, "seed of Transition Simulation and the angles")
      ->capture_default_str()
      ->check(seed_value());
  cmd->add_option("--rotations", step->rotations, "rotated copies to draw")->capture_default_str()->check(at_least(0));
  auto fit = std::make_shared<jobs::InspectFitOptions>();
  cmd->add_option("--checkpoint", fit->checkpoint,
                  "a trained checkpoint: its per-dimension fit on the demonstrations (--data, default its own)");
  cmd->add_option("--demos", fit->demos, "with --checkpoint: the first N demonstrations of the file (default: all)")
      ->check(at_least(1));
  cmd->callback([file, step, fit] {
    if (!fit->checkpoint.empty()) {
      if (!step->out.empty()) throw Error("inspect: --checkpoint and --out are two different inspections; give one");
      fit->data = step->data.empty() ? *file : step->data;
      std::cout << jobs::describe_fit(jobs::inspect_fit(*fit));
      return;
    }
    if (!step->out.empty()) {
      if (step->data.empty()) step->data = *file;
      if (step->data.empty()) throw Error("inspect --out needs --data FILE");
      const nlohmann::json summary = jobs::inspect_step(*step);
      std::cout << "wrote " << summary["pictures"] << " pictures of demo " << step->episode << " step " << step->step
                << " to " << step->out << " (sheet.png shows them all)\n";
      return;
    }
    if (file->empty()) throw Error("inspect needs a FILE (or --data FILE --episode E --step T --out DIR)");
    std::cout << jobs::describe_demo_file(*file);
  });
}

}  // namespace seil::app
