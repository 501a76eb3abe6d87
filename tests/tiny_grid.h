#pragma once
// The smallest experiment grid that exercises everything: two CNN BC runs (seeds 0 and 1) on
// one Block in Bowl demonstration each, with a four-channel network.
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace seil::test {

// Writes DIR/grid.json and returns its path.
inline std::string write_tiny_grid(const std::string& dir, int steps, int eval_every, int eval_episodes) {
  const std::string path = dir + "/grid.json";
  std::ofstream(path) << nlohmann::json{{"tasks", {"block_in_bowl"}},
                                        {"methods", {"cnn_bc"}},
                                        {"demos", {1}},
                                        {"seeds", {0, 1}},
                                        {"threads_per_run", 1},
                                        {"config",
                                         {{"steps", steps},
                                          {"batch_size", 4},
                                          {"eval_every", eval_every},
                                          {"eval_episodes", eval_episodes},
                                          {"precision", "fp32"},
                                          {"policy", {{"n_hidden", 4}}}}}};
  return path;
}

// An experiment's results.csv without its two timing columns, which differ between any two
// runs of the same grid.
inline std::string results_without_times(const std::string& path) {
  std::ifstream file(path);
  std::istringstream in(std::string(std::istreambuf_iterator<char>(file), {}));
  std::string out, line;
  while (std::getline(in, line)) {
    for (int i = 0; i < 2; ++i) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

}  // namespace seil::test
