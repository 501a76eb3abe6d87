// `seil experiment --backend slurm` against a real Slurm: a one-node cluster of Debian's
// slurm-wlm started on 127.0.0.1 for this test (scripts/slurm_cluster.sh) and stopped after it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "command_runner.h"
#include "seil/experiment/slurm_backend.h"
#include "tiny_grid.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using test::read_text;

const std::string kSeil = SEIL_BINARY;
const std::string kClusterScript = std::string(SEIL_SOURCE_DIR) + "/scripts/slurm_cluster.sh";

class SlurmCluster : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::string(SEIL_TEST_TMP) + "/slurm/" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const test::CommandResult r =
        test::run_shell(kClusterScript + " start " + dir_ + "/cluster 2", dir_ + "/start.log");
    started_ = r.status == 0;
    ASSERT_TRUE(started_) << r.err;
    setenv("SLURM_CONF", (dir_ + "/cluster/slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    test::run_shell(kClusterScript + " stop " + dir_ + "/cluster", dir_ + "/stop.log");
    unsetenv("SLURM_CONF");
  }
  void SetUp() override { ASSERT_TRUE(started_) << read_text(dir_ + "/start.log"); }

  static test::CommandResult run(const std::string& command) { return test::run_shell(command, dir_ + "/last.log"); }

  // Waits until `done` or `seconds` pass; false on the timeout.
  static bool wait_until(const std::function<bool()>& done, int seconds) {
    for (int i = 0; i < seconds * 5; ++i) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return done();
  }

  static inline std::string dir_;
  static inline bool started_ = false;
};

TEST_F(SlurmCluster, AGridRunsARequeuedTaskResumesFinishedRunsAreSkippedAndResultsEqualTheLocalRun) {
  const std::string grid = test::write_tiny_grid(dir_, 1200, 300, 1);
  const std::string out = dir_ + "/slurm_experiment";
  const std::string submit = kSeil + " experiment --grid " + grid + " --out " + out + " --backend slurm";
  const test::CommandResult first = run(submit);
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_NE(first.err.find("2 to submit (2 demonstration sets to collect first)"), std::string::npos) << first.err;
  const nlohmann::json submitted = nlohmann::json::parse(read_text(out + "/slurm/submission_1/submitted.json"));
  const std::string train_job = submitted["train_job"];
  ASSERT_FALSE(train_job.empty());
  EXPECT_EQ(submitted["train"][0], "runs/block_in_bowl/cnn_bc/demos1/seed0");

  // Once seed 0 has a checkpoint, its task is killed and requeued, as a preemption would.
  const std::string seed0 = out + "/runs/block_in_bowl/cnn_bc/demos1/seed0";
  // The bounds are generous: the suite runs two tests at once on two cores, and once failed here
  // at tighter ones under that load.
  ASSERT_TRUE(wait_until([&] { return fs::exists(seed0 + "/last.ckpt"); }, 240)) << read_text(seed0 + "/train.log");
  const test::CommandResult requeue = run("scontrol requeue " + train_job + "_0");
  ASSERT_EQ(requeue.status, 0) << requeue.err;
  // Slurm holds a requeued job for two minutes before it may start again; the test does not wait.
  const std::string task_state = "squeue --noheader --array --jobs=" + train_job + "_0 --format=%T";
  ASSERT_TRUE(wait_until([&] { return run(task_state).err.rfind("PENDING", 0) == 0; }, 90)) << run(task_state).err;
  // Not at once: slurmd refuses a relaunch whose credential falls in the same second as the
  // requeue's revocation of the old one ("Job credential revoked"), and the task then fails.
  ASSERT_EQ(run("scontrol update jobid=" + train_job + "_0 starttime=now+3").status, 0);

  // Everything ends, the aggregation job included.
  const std::string queue = "squeue --noheader --array --states=" + std::string(experiment::kUnfinishedJobStates) +
                            " --jobs=" + train_job + "," + std::string(submitted["aggregate_job"]);
  ASSERT_TRUE(wait_until([&] { return run(queue).err.empty(); }, 480)) << run("squeue").err;
  const std::string log = read_text(seed0 + "/train.log");
  EXPECT_NE(log.find("resuming from " + seed0 + "/last.ckpt at step"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(seed0 + "/summary.json")) << log;
  ASSERT_TRUE(fs::exists(out + "/results.csv")) << read_text(out + "/aggregate.log");

  // The same command again submits nothing: both runs are finished.
  const test::CommandResult again = run(submit);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(
      again.err.find("2 finished before, 0 reused from other experiments, 0 already in Slurm's queue, 0 to submit"),
      std::string::npos)
      << again.err;
  EXPECT_FALSE(fs::exists(out + "/slurm/submission_2"));
  const test::CommandResult status = run(kSeil + " experiment --grid " + grid + " --out " + out + " --status");
  EXPECT_NE(status.err.find("2 runs: 2 done"), std::string::npos) << status.err;

  // The same grid on the local backend gives the same results.
  const std::string local = dir_ + "/local_experiment";
  ASSERT_EQ(run(kSeil + " experiment --grid " + grid + " --out " + local).status, 0);
  EXPECT_EQ(test::results_without_times(out + "/results.csv"), test::results_without_times(local + "/results.csv"));
}

}  // namespace
}  // namespace seil
