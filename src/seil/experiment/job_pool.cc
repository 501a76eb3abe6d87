#include "seil/experiment/job_pool.h"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <thread>

#include "seil/core/error.h"
#include "seil/core/interrupt.h"
#include "seil/core/stopwatch.h"
#include "seil/experiment/child_process.h"

namespace seil::experiment {

PoolOutcome run_pool(std::deque<Job> jobs, int parallel) {
  PoolOutcome outcome;
  std::map<pid_t, Job> running;
  std::map<pid_t, Stopwatch> started;
  const std::size_t total = jobs.size();
  const Stopwatch pool_clock;
  bool forwarded = false;
  while (!jobs.empty() || !running.empty()) {
    if (interrupt_requested()) {
      outcome.interrupted = true;
      jobs.clear();  // what has not started stays pending
      if (!forwarded) {
        for (const auto& [pid, job] : running) kill(pid, SIGTERM);
        forwarded = true;
      }
    }
    while (!outcome.interrupted && !jobs.empty() && static_cast<int>(running.size()) < parallel) {
      Job job = std::move(jobs.front());
      jobs.pop_front();
      spdlog::info("experiment: start {} (log {})", job.label, job.log);
      try {
        const pid_t pid = start_process(job.argv, job.log);
        running.emplace(pid, std::move(job));
        started[pid] = Stopwatch();
      } catch (const Error& e) {
        outcome.failed.push_back(job.label + " (" + e.what() + ")");  // the others still run
      }
    }
    int code = 0;
    const pid_t pid = poll_child(&code);
    if (pid < 0) {  // our children are gone without being reaped here: nothing left to wait for
      for (const auto& [p, job] : running) outcome.failed.push_back(job.label + " (lost)");
      running.clear();
      continue;
    }
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    if (code == 0) {
      ++outcome.succeeded;
      // The pace so far (wall time per finished job, the parallel ones overlapping) times
      // what is left: a rough guide, since runs that fail their evaluations cost more.
      const std::size_t left = total - outcome.succeeded - outcome.failed.size();
      const double per_job = pool_clock.seconds() / outcome.succeeded;
      spdlog::info("experiment: finished {} in {:.1f} min ({}/{} of this invocation's jobs; about {:.1f} h left)",
                   it->second.label, started[pid].seconds() / 60.0, outcome.succeeded, total,
                   per_job * static_cast<double>(left) / 3600.0);
    } else if (!outcome.interrupted || code != 1) {  // after an interrupt, 1 is the checkpointed stop
      outcome.failed.push_back(it->second.label + " (exit " + std::to_string(code) + ", see " + it->second.log + ")");
      spdlog::warn("experiment: {} failed with exit code {} (see {})", it->second.label, code, it->second.log);
    }
    running.erase(it);
    started.erase(pid);
  }
  return outcome;
}

}  // namespace seil::experiment
