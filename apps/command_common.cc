#include "command_common.h"

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "seil/core/error.h"

namespace seil::app {
namespace {

std::atomic<int> g_signal{0};

extern "C" void on_signal(int signal) { g_signal = signal; }

}  // namespace

void prepare_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir + ": --out exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
}

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool interrupt_requested() { return g_signal != 0; }

void throw_if_interrupted() {
  if (g_signal != 0) throw Error("interrupted by signal " + std::to_string(g_signal.load()) + "; partial output removed");
}

}  // namespace seil::app
