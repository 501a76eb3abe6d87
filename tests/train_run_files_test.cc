// The files of a run's folder: what the trainer writes is what every reader reads, files
// written before the contract still read, and damage is named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "error_of.h"
#include "seil/core/error.h"
#include "seil/data/json_file.h"
#include "seil/train/run_files.h"

namespace seil {
namespace {

using testing::error_of;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/run_files/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(RunFiles, ASummaryReadsBackAsWritten) {
  train::TrainSummary s;
  s.method = "seil";
  s.task = "block_stacking";
  s.demos = 2;
  s.demo_seeds = {18446744073709551615ull, 3};
  s.steps = 1000;
  s.evals = {{500, 0.25}, {1000, 0.5}};
  s.best_success_rate = 0.5;
  s.best_step = 1000;
  s.last_success_rate = 0.5;
  s.buffer.samples = 1335;
  s.buffer.bytes = 22000000;
  s.checkpoints = {"OUT/best.ckpt", "OUT/last.ckpt"};
  const std::string path = tmp_dir("round_trip") + "/summary.json";
  data::write_json(path, s);
  const train::TrainSummary back = train::read_train_summary(path);
  EXPECT_EQ(back.demo_seeds, s.demo_seeds);
  ASSERT_EQ(back.evals.size(), 2u);
  EXPECT_EQ(back.evals[1].step, 1000);
  EXPECT_EQ(back.evals[1].success_rate, 0.5);
  EXPECT_EQ(back.last_success_rate, 0.5);
  EXPECT_EQ(back.buffer.samples, 1335u);
  EXPECT_EQ(back.checkpoints.last, "OUT/last.ckpt");
  // No evaluation: the last rate is null, not a number.
  s.evals.clear();
  s.last_success_rate.reset();
  data::write_json(path, s);
  EXPECT_TRUE(data::read_json_file(path, "x")["last_success_rate"].is_null());
  EXPECT_FALSE(train::read_train_summary(path).last_success_rate.has_value());
}

TEST(RunFiles, ASummaryWrittenBeforeTheContractReads) {
  const train::TrainSummary s =
      train::read_train_summary(std::string(SEIL_TEST_DATA) + "/train_summary_before_contract.json");
  EXPECT_EQ(s.method, "cnn_bc");
  EXPECT_EQ(s.demos, 1);
  EXPECT_EQ(s.demo_seeds, std::vector<std::uint64_t>{16294208416658607535ull});
  ASSERT_EQ(s.evals.size(), 6u);
  EXPECT_EQ(s.best_step, 2500);
  EXPECT_EQ(s.buffer.expert, 29);
}

TEST(RunFiles, DamagedFilesNameTheFieldAndRunConfigsRefuseKeysTheyDoNotHave) {
  const std::string dir = tmp_dir("damaged");
  std::ofstream(dir + "/summary.json") << R"({"steps": 10, "evals": [{"step": "x"}]})";
  EXPECT_EQ(error_of([&] { train::read_train_summary(dir + "/summary.json"); }),
            dir + "/summary.json: field 'evals/0/step': expected an integer from -2147483648 to 2147483647, got \"x\"");
  std::ofstream(dir + "/config.json") << R"({"train": {}, "stepz": 5})";
  EXPECT_EQ(
      error_of([&] { train::read_run_config(dir + "/config.json"); }),
      dir + "/config.json: field 'stepz' is not a key of a run's config.json (training settings go inside 'train')");
  std::ofstream(dir + "/config.json") << R"({"train": {"steps": 5}, "max_demos": 2, "task": "block_in_bowl"})";
  const train::RunConfig c = train::read_run_config(dir + "/config.json");
  EXPECT_EQ(c.max_demos, 2);
  EXPECT_EQ(c.train["steps"], 5);
  EXPECT_EQ(c.command, "train");
}

TEST(RunFiles, MetricsKeepTheLastEvaluationPerStepAndSkipATornLine) {
  const std::string path = tmp_dir("metrics") + "/metrics.jsonl";
  EXPECT_TRUE(train::read_metrics_evals(path).empty());  // no file yet
  {
    std::ofstream out(path);
    out << train::metrics_loss_line(50, 0.5).dump() << "\n";
    out << train::metrics_eval_line({100, 0.25, 5, 20, 40.0, 3.0}).dump() << "\n";
    out << train::metrics_eval_line({200, 0.5, 10, 20, 30.0, 3.0}).dump() << "\n";
    out << train::metrics_eval_line({200, 0.75, 15, 20, 30.0, 3.0}).dump() << "\n";  // logged again after a resume
    out << R"({"eval": {"step": 300, "succ)";                                        // torn by a kill
  }
  const std::vector<train::EvalRecord> evals = train::read_metrics_evals(path);
  ASSERT_EQ(evals.size(), 2u);
  EXPECT_EQ(evals[0].step, 100);
  EXPECT_EQ(evals[0].successes, 5);
  EXPECT_EQ(evals[1].success_rate, 0.75);
}

}  // namespace
}  // namespace seil
