#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.h"
#include "seil/jobs/train.h"
#include "seil/train/train_config.h"

namespace seil::app {

void add_config_command(CLI::App& app) {
  auto o = std::make_shared<jobs::TrainOptions>();
  auto reference = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "config", "print the training settings a run would use (JSON), or the reference of every setting");
  CLI::Option* method = cmd->add_option("--method", o->method, name_list(train::method_names(), " or "))
                            ->capture_default_str()
                            ->check(CLI::IsMember(train::method_names()));
  CLI::Option* protocol = cmd->add_option("--protocol", o->protocol, name_list(train::protocol_names(), " or "))
                              ->capture_default_str()
                              ->check(CLI::IsMember(train::protocol_names()));
  CLI::Option* file = cmd->add_option("--config", o->config_file, "JSON file overriding any training setting");
  cmd->add_flag("--reference", *reference, "every setting with its defaults, range and meaning (docs/config.md)")
      ->excludes(method)
      ->excludes(protocol)
      ->excludes(file);
  cmd->callback([o, reference] {
    if (*reference) {
      std::cout << train::settings_reference_markdown();
    } else {
      std::cout << to_json(jobs::train_setup_of(*o).config).dump(2) << "\n";
    }
  });
}

}  // namespace seil::app
