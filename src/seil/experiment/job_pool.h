#pragma once
// Other seil processes run side by side: a queue of jobs, at most N at once, each in its own
// process with its output appended to its own log, so that a crash or an interruption stays
// inside its job.
#include <deque>
#include <string>
#include <vector>

namespace seil::experiment {

struct Job {
  std::string label;
  std::vector<std::string> argv;
  std::string log;
};

struct PoolOutcome {
  int succeeded = 0;
  std::vector<std::string> failed;  // labels, with their logs
  bool interrupted = false;
};

// Runs `jobs`, at most `parallel` at once. On an interrupt, stops starting jobs, passes the
// signal on to the running ones (so they checkpoint) and waits for them.
PoolOutcome run_pool(std::deque<Job> jobs, int parallel);

}  // namespace seil::experiment
