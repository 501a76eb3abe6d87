#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "seil/data/demo_upgrade.h"

namespace seil::app {

void add_upgrade_command(CLI::App& app) {
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "upgrade",
      "rewrite a demonstration file without a checksum (older seil, or another program) as one with it; OUT "
      "may be IN (docs/datasets.md)");
  cmd->add_option("in", *in, "the demonstration file to read")->required();
  cmd->add_option("out", *out, "the checksummed file to write (IN itself replaces it once the copy is complete)")
      ->required();
  cmd->callback([in, out] {
    const data::UpgradeResult result = data::upgrade_demo_file(*in, *out);
    if (!result.written) {
      std::cout << *in << ": has a checksum already; left as it is\n";
      return;
    }
    std::cout << "wrote " << *out << ": " << result.num_demos
              << (result.num_demos == 1 ? " demonstration, " : " demonstrations, ") << result.total_samples
              << " samples, checksummed" << (result.had_checksum ? "" : " (" + *in + " had no checksum)") << "\n";
  });
}

}  // namespace seil::app
