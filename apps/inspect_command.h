#pragma once
// `seil inspect FILE`: a summary of a demonstration file.
#include <CLI/CLI.hpp>
#include <string>

namespace seil::app {

void add_inspect_command(CLI::App& app);
// The summary text of a demonstration file; throws seil::Error on a bad file.
std::string describe_demo_file(const std::string& path);

}  // namespace seil::app
