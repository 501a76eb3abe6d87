#include "seil/experiment/plots.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "seil/core/error.h"
#include "seil/experiment/child_process.h"

namespace seil::experiment {

PlotOutcome draw_experiment_plots(const std::string& dir) {
  namespace fs = std::filesystem;
  const char* from_env = std::getenv("SEIL_PLOT_SCRIPT");
  const std::string script = from_env != nullptr && *from_env != '\0' ? from_env : SEIL_PLOT_SCRIPT;
  const std::string python = "/usr/bin/python3";
  PlotOutcome outcome;
  const std::string log = dir + "/plots/plot.log";
  std::error_code ec;
  fs::create_directories(dir + "/plots", ec);
  fs::remove(log, ec);
  if (!fs::exists(python)) {
    outcome.error = python + " is missing (scripts/setup.sh installs it with python3-matplotlib)";
    return outcome;
  }
  if (!fs::exists(script)) {
    outcome.error = script + ": the plot script is missing";
    return outcome;
  }
  int code = 0;
  try {
    code = wait_child(start_process({python, script, dir}, log));
  } catch (const Error& e) {
    outcome.error = e.what();
    return outcome;
  }
  if (code != 0) {
    outcome.error = script + " failed with exit code " + std::to_string(code) + " (see " + log + ")";
    return outcome;
  }
  for (const auto& f : fs::directory_iterator(dir + "/plots")) {
    if (f.path().extension() == ".png") outcome.written.push_back(f.path().string());
  }
  std::sort(outcome.written.begin(), outcome.written.end());
  return outcome;
}

}  // namespace seil::experiment
