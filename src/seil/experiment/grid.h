#pragma once
// An experiment grid: tasks x variants x demonstration counts x seeds, read from a JSON file
// and expanded into one training run per cell, each with its own folder. A variant is a
// method plus settings on top of it (an ablation: "SEIL without data balancing" is seil with
// buffer/ts/data_balancing false). The file format is in README.md ("Experiment grids").
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "seil/train/train_config.h"

namespace seil::experiment {

struct GridVariant {
  std::string name;  // the row label of the table and the run folder's name
  std::string method;
  nlohmann::json config = nlohmann::json::object();  // training settings over the method's defaults
};

struct GridRun {
  std::string task;
  GridVariant variant;
  std::string protocol;
  int demos = 0;
  std::uint64_t seed = 0;
  train::TrainConfig config;  // the full config the run trains with (protocol, method, overrides, seed)
  nlohmann::json overrides;   // the grid's and the variant's settings, as written in the file
  std::string dir;            // relative to the experiment folder: runs/TASK/VARIANT/demosN/seedS
  std::string data;           // relative: data/TASK/seedS/demos.h5
};

// The demonstrations one (task, seed) pair needs: enough for the largest count of any run.
struct GridData {
  std::string task;
  std::uint64_t seed = 0;
  int episodes = 0;
  std::string dir;  // relative: data/TASK/seedS
};

struct Grid {
  std::vector<GridRun> runs;  // in file order: sub-grid, task, variant, demos, seed
  std::vector<GridData> data;
  std::vector<std::string> tasks;     // in the registry's order, for the table's column groups
  std::vector<std::string> variants;  // first-seen order, for the table's rows
  int parallel = 1;                   // runs at once
  int threads_per_run = 0;            // 0: the machine's cores / parallel
};

// Parses a grid (the top-level object, optionally with "grids": [sub-grids] that inherit its
// keys) and checks every run's settings, so a typo fails before any run starts. Throws
// seil::Error naming `source` and the field.
Grid parse_grid(const nlohmann::json& j, const std::string& source);
Grid read_grid(const std::string& path);

}  // namespace seil::experiment
