#pragma once
// Experiment grids on a Slurm cluster: the jobs the local backend would run in its process pool,
// submitted instead as Slurm job arrays (one array task per job), the demonstrations' array
// first and the training array after it (--dependency=afterok), then one aggregation job
// (afterany) that writes results.csv, the table and the plots. Every file lives under the
// experiment folder, which must be on a filesystem every node sees:
//
//   DIR/slurm/submission_N/collect.sbatch, collect.tasks   the scripts and their task lines
//   DIR/slurm/submission_N/train.sbatch, train.tasks
//   DIR/slurm/submission_N/aggregate.sbatch
//   DIR/slurm/submission_N/submitted.json                  job ids and each task's label
//
// Training tasks are requeueable: on preemption or `scontrol requeue` Slurm sends SIGTERM,
// seil train saves its checkpoint, and the requeued task resumes from it.
#include <map>
#include <string>
#include <vector>

#include "seil/experiment/job_pool.h"

namespace seil::experiment {

struct SlurmOptions {
  std::string experiment_dir;
  std::string job_name;                     // every job of this experiment carries it (squeue -n)
  std::string extra_args;                   // --slurm-args, split on whitespace, passed to every sbatch
  int cpus_per_task = 1;                    // of each training task
  std::vector<std::string> aggregate_argv;  // the seil command that aggregates the results
};

struct SlurmSubmission {
  std::string folder;                                 // DIR/slurm/submission_N
  std::string collect_job, train_job, aggregate_job;  // Slurm job ids ("" where none was needed)
};

// Submits `collect` and `train` (either may be empty). Throws seil::Error naming the command
// and Slurm's message if sbatch fails.
SlurmSubmission submit_to_slurm(const std::vector<Job>& collect, const std::vector<Job>& train,
                                const SlurmOptions& options);

// Every state of a job that has not ended, for squeue --states. squeue's default list leaves out
// REQUEUED and REQUEUE_HOLD: a task that is being requeued would look finished.
inline constexpr const char* kUnfinishedJobStates =
    "PENDING,RUNNING,SUSPENDED,COMPLETING,CONFIGURING,REQUEUED,REQUEUE_FED,REQUEUE_HOLD,RESIZING,SIGNALING,STAGE_OUT,"
    "STOPPED";

// The labels of this experiment's jobs that Slurm still has queued or running, with their
// state ("PENDING", "RUNNING", ...), from every earlier submission's submitted.json and squeue.
std::map<std::string, std::string> active_slurm_jobs(const std::string& experiment_dir, const std::string& job_name);

// The command line that runs `argv` with its output appended to `log`, quoted for sh.
std::string shell_command(const std::vector<std::string>& argv, const std::string& log);

}  // namespace seil::experiment
