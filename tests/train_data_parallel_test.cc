// One run over several processes: `seil train --nproc N` (and any launcher's RANK, WORLD_SIZE,
// MASTER_ADDR, MASTER_PORT) against the same run in one process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "checkpoint_weights.h"
#include "command_runner.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using test::read_text;

const std::string kSeil = SEIL_BINARY;

class DataParallel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in a process of its own, side by side: a folder per process.
    dir_ = std::string(SEIL_TEST_TMP) + "/data_parallel/" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const test::CommandResult r = test::run_shell(
        kSeil + " collect --task block_in_bowl --episodes 1 --camera-resolution 32 --workers 1 --out " + dir_ + "/d",
        dir_ + "/collect.log");
    ASSERT_EQ(r.status, 0) << r.err;
    std::ofstream(dir_ + "/cfg.json") << R"({"batch_size": 8, "precision": "fp32", "threads": 1, "log_every": 1,
                                             "policy": {"n_hidden": 4}})";
    std::ofstream(dir_ + "/cfg_shards.json") << R"({"batch_size": 8, "precision": "fp32", "threads": 1, "log_every": 1,
                                                    "policy": {"n_hidden": 4}, "gradient_shards": 2})";
  }
  // A CNN BC run (no batch norm: the shards' statistics would differ) of `steps` steps.
  static std::string train(const std::string& out, int steps, const std::string& config = "cfg.json") {
    return kSeil + " train --method cnn_bc --eval-episodes 0 --eval-every 5 --config " + dir_ + "/" + config +
           " --data " + dir_ + "/d/demos.h5 --out " + dir_ + "/" + out + " --steps " + std::to_string(steps);
  }
  static test::CommandResult run(const std::string& command) { return test::run_shell(command, dir_ + "/last.log"); }
  // Two runs that differ only in how the batch's gradient was summed: the same loss at every
  // step, and the same weights but for a few. Adam divides each gradient by its own running
  // size, so a gradient that is nearly zero (a sum that cancels) keeps its summation-order
  // noise at full size in the update: those few weights drift apart, by up to a few 1e-4 in
  // 20 steps (docs/cluster.md has the measurement).
  static void expect_same_training(const std::string& a, const std::string& b) {
    const torch::Tensor d =
        (test::flat_weights(dir_ + "/" + a + "/last.ckpt") - test::flat_weights(dir_ + "/" + b + "/last.ckpt")).abs();
    const double within = (d <= 1e-5).to(torch::kFloat64).mean().item<double>();
    std::cout << a << " vs " << b << ": " << 100 * within << " % of the weights within 1e-5, the largest difference "
              << d.max().item<double>() << "\n";
    EXPECT_GT(within, 0.95);
    EXPECT_LT(d.max().item<double>(), 1e-3);
    const std::vector<double> la = losses(a), lb = losses(b);
    ASSERT_EQ(la.size(), lb.size());
    for (std::size_t i = 0; i < la.size(); ++i) EXPECT_NEAR(la[i], lb[i], 1e-5 * la[i]) << "step " << i + 1;
  }
  static std::vector<double> losses(const std::string& run) {
    std::istringstream in(read_text(dir_ + "/" + run + "/metrics.jsonl"));
    std::vector<double> out;
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.contains("loss")) out.push_back(j["loss"]);
    }
    return out;
  }
  static inline std::string dir_;
};

TEST_F(DataParallel, TwoProcessesEndWithTheWeightsOfOneAtTheSameGlobalBatch) {
  ASSERT_EQ(run(train("one", 20)).status, 0);
  const test::CommandResult two = run(train("two", 20) + " --nproc 2");
  ASSERT_EQ(two.status, 0) << two.err << read_text(dir_ + "/two/rank_1.log");
  expect_same_training("one", "two");
  EXPECT_EQ(losses("two").size(), 20u);
  EXPECT_GT(test::flat_weights(dir_ + "/one/last.ckpt").abs().max().item<double>(), 0.0);
  // Rank 0 alone writes the run's files; rank 1 only logs.
  EXPECT_TRUE(fs::exists(dir_ + "/two/summary.json"));
  EXPECT_TRUE(fs::exists(dir_ + "/two/rank_1.log"));
}

// Summed in the same order, the gradients are the same numbers: one process computing the
// batch's two halves in turn (gradient_shards 2) takes the two processes' steps exactly.
TEST_F(DataParallel, OneProcessWithTwoGradientShardsEndsWithTheWeightsOfTwoProcesses) {
  ASSERT_EQ(run(train("one_sharded", 20, "cfg_shards.json")).status, 0);
  const test::CommandResult two = run(train("two_sharded", 20) + " --nproc 2");
  ASSERT_EQ(two.status, 0) << two.err << read_text(dir_ + "/two_sharded/rank_1.log");
  const torch::Tensor a = test::flat_weights(dir_ + "/one_sharded/last.ckpt");
  const torch::Tensor b = test::flat_weights(dir_ + "/two_sharded/last.ckpt");
  const double largest = (a - b).abs().max().item<double>();
  std::cout << "gradient_shards 2 vs --nproc 2: the largest weight difference " << largest << "\n";
  EXPECT_EQ(largest, 0.0);  // the issue asks 1e-5; the same sums give the same bits
  EXPECT_GT(a.abs().max().item<double>(), 0.0);
  const std::vector<double> la = losses("one_sharded"), lb = losses("two_sharded");
  ASSERT_EQ(la.size(), 20u);
  ASSERT_EQ(lb.size(), 20u);
  for (std::size_t i = 0; i < la.size(); ++i) EXPECT_NEAR(la[i], lb[i], 1e-6 * la[i]) << "step " << i + 1;
}

TEST_F(DataParallel, AResumedTwoProcessRunEqualsAnUninterruptedOne) {
  ASSERT_EQ(run(train("whole", 20)).status, 0);
  ASSERT_EQ(run(train("parts", 10) + " --nproc 2").status, 0);
  const test::CommandResult resumed = run(train("parts", 20) + " --nproc 2");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming from " + dir_ + "/parts/last.ckpt at step 10"), std::string::npos)
      << resumed.err;
  expect_same_training("whole", "parts");
}

TEST_F(DataParallel, ARankThatDiesEndsTheRunWithAClearError) {
  const pid_t launcher = test::start_shell(train("dies", 1000000) + " --nproc 2", dir_ + "/dies.log");
  // Rank 1 is the child that logs to rank_1.log; it is killed once training runs.
  ASSERT_TRUE([&] {
    for (int i = 0; i < 300; ++i) {
      if (fs::exists(dir_ + "/dies/last.ckpt")) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }()) << read_text(dir_ + "/dies.log");
  const test::CommandResult killed = run("pkill -KILL -f 'train.*--out " + dir_ + "/dies --steps 1000000$' -P " +
                                         std::to_string(launcher) + " --newest");
  ASSERT_EQ(killed.status, 0) << killed.err;
  const auto start = std::chrono::steady_clock::now();
  const int status = test::wait_exit(launcher);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60));
  EXPECT_EQ(status, 1);
  EXPECT_NE(read_text(dir_ + "/dies.log").find("seil: error: train --nproc 2: rank "), std::string::npos)
      << read_text(dir_ + "/dies.log");
}

TEST_F(DataParallel, BadLauncherVariablesAndBatchesAreOneLineErrors) {
  test::CommandResult r = run("RANK=5 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29512 " + train("bad", 2));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("RANK: expected an integer from 0 to 1, got '5'"), std::string::npos) << r.err;
  r = run("RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 " + train("bad", 2));
  EXPECT_NE(r.err.find("MASTER_PORT: not set"), std::string::npos) << r.err;
  r = run(train("bad3", 2) + " --nproc 3");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("batch_size 8 does not split evenly over 3 processes"), std::string::npos) << r.err;
  std::ofstream(dir_ + "/cfg_bad_shards.json") << R"({"batch_size": 8, "gradient_shards": 3})";
  r = run(train("bad4", 2, "cfg_bad_shards.json"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("field 'gradient_shards': must divide batch_size 8, got 3"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace seil
