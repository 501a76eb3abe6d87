#include "seil/core/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstddef>

#include "seil/core/error.h"

namespace seil {
namespace {

std::atomic<int> g_signal{0};

// The processes this one started, for a forced stop to kill. Written by the main thread and
// read by the signal handler, so plain lock-free slots (0: empty).
constexpr int kMaxChildren = 64;
std::atomic<pid_t> g_children[kMaxChildren];

void say(const char* text, std::size_t length) {
  const ssize_t ignored = write(STDERR_FILENO, text, length);
  (void)ignored;
}

// The first signal asks for a clean stop at the next safe point; a second stops at once
// (a run still building its buffer or evaluating would otherwise finish that first), and
// takes the children with it. Only async-signal-safe calls here.
extern "C" void on_signal(int signal) {
  if (g_signal.exchange(signal) != 0) {
    for (auto& child : g_children) {
      const pid_t pid = child.load();
      if (pid > 0) kill(pid, SIGKILL);
    }
    static const char now[] = "seil: second interrupt: stopped at once\n";
    say(now, sizeof(now) - 1);
    _exit(128 + signal);
  }
  static const char soon[] = "seil: stopping at the next safe point (interrupt again to stop at once)\n";
  say(soon, sizeof(soon) - 1);
}

}  // namespace

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool interrupt_requested() { return g_signal != 0; }

void clear_interrupt() { g_signal = 0; }

void track_child(pid_t pid) {
  for (auto& child : g_children) {
    pid_t empty = 0;
    if (child.compare_exchange_strong(empty, pid)) return;
  }
  throw Error("more than " + std::to_string(kMaxChildren) + " child processes at once");
}

void untrack_child(pid_t pid) {
  for (auto& child : g_children) {
    pid_t expected = pid;
    if (child.compare_exchange_strong(expected, 0)) return;
  }
}

void throw_if_interrupted() {
  if (g_signal != 0)
    throw Error("interrupted by signal " + std::to_string(g_signal.load()) + "; partial output removed");
}

}  // namespace seil
