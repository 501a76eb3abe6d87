#pragma once
// `seil inspect FILE`: a summary of a demonstration file.
// `seil inspect --data FILE --episode E --step T --out DIR`: pictures of one step's
// training samples (the observation, its Transition Simulation samples, rotated copies),
// with their actions drawn, so that a person can check TS and the augmentation by eye.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace seil::app {

struct InspectStepOptions {
  std::string data;
  int episode = 0;
  int step = 0;
  std::string out;
  std::uint64_t seed = 0;
  int rotations = 6;  // rotated copies to draw (the first is a quarter turn)
};

void add_inspect_command(CLI::App& app);
// The summary text of a demonstration file; throws seil::Error on a bad file.
std::string describe_demo_file(const std::string& path);
// Writes the pictures and index.json; returns the summary.
nlohmann::json inspect_step(const InspectStepOptions& options);

}  // namespace seil::app
