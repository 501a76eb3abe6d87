// The command line as a user meets it: outputs, summaries, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "seil/augment/rotation_augmentation.h"
#include "seil/core/camera_frame.h"
#include "seil/core/cpu_info.h"
#include "seil/core/error.h"
#include "seil/data/demo_file.h"
#include "seil/data/training_buffer.h"
#include "seil/imageio/png_writer.h"
#include "seil/jobs/collect.h"
#include "seil/jobs/inspect.h"
#include "seil/jobs/train.h"
#include "seil/obs/projection.h"
#include "seil/perf/pipeline_bench.h"
#include "seil/viz/observation_picture.h"

namespace seil::app {
namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/apps_cli/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs the seil binary; returns its exit status, and its stderr in `err`.
int run_seil(const std::string& args, std::string* err = nullptr) {
  // One file per test: ctest runs the CLI tests in parallel processes.
  const std::string err_file = std::string(SEIL_TEST_TMP) + "/apps_cli/stderr_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const int status = std::system((std::string(SEIL_BINARY) + " " + args + " >/dev/null 2>" + err_file).c_str());
  if (err) *err = read_bytes(err_file);
  return WEXITSTATUS(status);
}

// The same, with standard output and standard error together in `text`.
int run_seil_output(const std::string& args, std::string* text) {
  const std::string out_file = std::string(SEIL_TEST_TMP) + "/apps_cli/output_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const int status = std::system((std::string(SEIL_BINARY) + " " + args + " >" + out_file + " 2>&1").c_str());
  *text = read_bytes(out_file);
  return WEXITSTATUS(status);
}

jobs::CollectOptions small_collect(const std::string& out, std::uint64_t seed = 5) {
  jobs::CollectOptions o;
  o.task = "block_stacking";
  o.episodes = 2;
  o.seed = seed;
  o.out = out;
  o.camera_resolution = 64;
  return o;
}

TEST(Collect, WritesDemosConfigAndSummary) {
  const std::string out = tmp_dir("collect");
  const nlohmann::json summary = jobs::run_collect(small_collect(out));
  EXPECT_EQ(summary["episodes"], 2);
  for (const char* key : {"task", "episodes", "successes", "success_rate", "mean_steps", "seconds"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(read_json(out + "/summary.json"), summary);
  const nlohmann::json config = read_json(out + "/config.json");
  EXPECT_EQ(config["task"], "block_stacking");
  EXPECT_EQ(config["simulation"]["cameras"][0]["resolution"], 64);
  const data::DemoFileHeader header = data::read_demo_header(out + "/demos.h5");
  EXPECT_EQ(header.num_demos, 2);
  EXPECT_EQ(header.env_args["env_name"], "block_stacking");
  EXPECT_FALSE(fs::exists(out + "/demos.h5.partial"));
  const std::string text = jobs::describe_demo_file(out + "/demos.h5");
  EXPECT_NE(text.find("2 demonstrations"), std::string::npos) << text;
  EXPECT_NE(text.find("checksum: CRC-32 of the whole file matches"), std::string::npos) << text;
}

TEST(Collect, SameSeedGivesByteIdenticalFileDifferentSeedDifferentStarts) {
  const std::string a = tmp_dir("same_a"), b = tmp_dir("same_b"), c = tmp_dir("other");
  jobs::run_collect(small_collect(a, 9));
  jobs::run_collect(small_collect(b, 9));
  jobs::run_collect(small_collect(c, 10));
  EXPECT_EQ(read_bytes(a + "/demos.h5"), read_bytes(b + "/demos.h5"));
  const Episode ea = data::read_demo(a + "/demos.h5", 0), ec = data::read_demo(c + "/demos.h5", 0);
  EXPECT_NE(ea.observations[0].sim_state, ec.observations[0].sim_state);
}

TEST(Collect, TwoWorkersWriteTheFileOneWorkerWrites) {
  const std::string a = tmp_dir("workers_1"), b = tmp_dir("workers_2");
  jobs::CollectOptions one = small_collect(a, 9), two = small_collect(b, 9);
  one.episodes = two.episodes = 3;
  one.workers = 1;
  two.workers = 2;
  const nlohmann::json sa = jobs::run_collect(one), sb = jobs::run_collect(two);
  EXPECT_EQ(read_bytes(a + "/demos.h5"), read_bytes(b + "/demos.h5"));
  EXPECT_EQ(sa["attempts"], sb["attempts"]) << "a wave's unneeded episodes are not counted";
  one.workers = -1;
  EXPECT_THROW(jobs::run_collect(one), Error);
}

TEST(Collect, BadOptionsFailBeforeWritingAnything) {
  const std::string out = tmp_dir("bad") + "/never";
  jobs::CollectOptions o = small_collect(out);
  o.task = "block_juggling";
  EXPECT_THROW(jobs::run_collect(o), Error);
  o = small_collect(out);
  o.episodes = 0;
  EXPECT_THROW(jobs::run_collect(o), Error);
  EXPECT_FALSE(fs::exists(out));
}

TEST(Collect, AFailedCollectKeepsTheEarlierFile) {
  const std::string out = tmp_dir("keep");
  jobs::run_collect(small_collect(out));
  const std::string before = read_bytes(out + "/demos.h5");
  jobs::CollectOptions o = small_collect(out, 77);
  o.max_attempts = 1;  // cannot reach 2 successes: the collect fails after writing a partial file
  const std::string config_before = read_bytes(out + "/config.json");
  try {
    jobs::run_collect(o);
    ADD_FAILURE() << "the collect should fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(an earlier collection) is left unchanged"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_bytes(out + "/demos.h5"), before);
  EXPECT_EQ(read_bytes(out + "/config.json"), config_before);  // still describes the file beside it
  EXPECT_FALSE(fs::exists(out + "/demos.h5.partial"));
}

TEST(Train, ARunsOwnConfigFileTrainsWhatThatRunTrained) {
  const std::string dir = tmp_dir("train_config");
  train::TrainConfig old = train::make_train_config("seil", "cpu");
  old.steps = 123;
  nlohmann::json train = to_json(old);
  train["policy"].erase("output");  // a run saved before the head output was a setting: tanh
  std::ofstream(dir + "/config.json") << nlohmann::json{{"train", train}}.dump();
  std::ofstream(dir + "/override.json") << train.dump();  // the bare object: an override
  jobs::TrainOptions o;
  o.config_file = dir + "/config.json";
  EXPECT_EQ(jobs::train_setup_of(o).config.policy.output, nn::HeadOutput::kTanh);
  EXPECT_EQ(jobs::train_setup_of(o).config.steps, 123);
  o.config_file = dir + "/override.json";
  EXPECT_EQ(jobs::train_setup_of(o).config.policy.output,
            nn::HeadOutput::kLinear);  // today's cpu protocol fills the rest
}

TEST(Train, TheConfigFilesDeviceHoldsUnlessTheFlagIsGivenAndBadFieldsNameTheFile) {
  const std::string dir = tmp_dir("train_config_checks");
  std::ofstream(dir + "/device.json") << R"({"device": "cuda:1"})";
  jobs::TrainOptions o;
  o.config_file = dir + "/device.json";
  EXPECT_EQ(jobs::train_setup_of(o).config.device, "cuda:1");
  o.device = "cpu";
  EXPECT_EQ(jobs::train_setup_of(o).config.device, "cpu");
  auto error_of = [](const jobs::TrainOptions& options) {
    try {
      jobs::train_setup_of(options);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::ofstream(dir + "/method.json") << R"({"method": "foo"})";
  o.config_file = dir + "/method.json";
  EXPECT_EQ(error_of(o).rfind(dir + "/method.json: field 'method': unknown method 'foo'", 0), 0u) << error_of(o);
  std::ofstream(dir + "/protocol.json") << R"({"method": "cnn_bc", "protocol": "gpu"})";
  o.config_file = dir + "/protocol.json";
  EXPECT_EQ(error_of(o).rfind(dir + "/protocol.json: field 'protocol': unknown protocol 'gpu'", 0), 0u) << error_of(o);
  // Both wrong: the method is reported first, as check_train_config and the flags report them.
  std::ofstream(dir + "/both.json") << R"({"method": "foo", "protocol": "gpu"})";
  o.config_file = dir + "/both.json";
  EXPECT_EQ(error_of(o).rfind(dir + "/both.json: field 'method': unknown method 'foo'", 0), 0u) << error_of(o);
  // A run's whole config.json trains on that run's demonstrations unless --demos says otherwise.
  std::ofstream(dir + "/one_demo_run.json") << nlohmann::json{{"train", {{"steps", 5}}}, {"max_demos", 1}}.dump();
  o.config_file = dir + "/one_demo_run.json";
  EXPECT_EQ(jobs::train_setup_of(o).max_demos, 1);
  o.demos = 2;
  EXPECT_EQ(jobs::train_setup_of(o).max_demos, 2);
  o.demos = 0;
  o.config_file = dir + "/device.json";  // an override file has no demonstrations of its own
  EXPECT_EQ(jobs::train_setup_of(o).max_demos, 0);
  // A max_demos that is not a count is an error naming it, --demos or not: the file is damaged.
  for (const char* bad : {"null", "1.5", "-1", "3000000000", "\"2\""}) {
    std::ofstream(dir + "/bad_demos.json") << R"({"train": {"steps": 5}, "max_demos": )" << bad << "}";
    o.config_file = dir + "/bad_demos.json";
    for (const int demos : {0, 3}) {
      o.demos = demos;
      EXPECT_EQ(
          error_of(o).rfind(
              dir + "/bad_demos.json: field 'max_demos': expected an integer from 0 to 2147483647, got " + bad, 0),
          0u)
          << bad << ": " << error_of(o);
    }
  }
  o.demos = 0;
  // A run's whole config.json: every key beside 'train' must be one such a file has.
  std::ofstream(dir + "/run.json") << nlohmann::json{{"train", {{"steps", 5}}}, {"stepz", 5}}.dump();
  o.config_file = dir + "/run.json";
  EXPECT_EQ(error_of(o).rfind(dir + "/run.json: field 'stepz' is not a key of a run's config.json", 0), 0u)
      << error_of(o);
  std::ofstream(dir + "/threads.json") << R"({"threads": 0})";
  o.config_file = dir + "/threads.json";
  EXPECT_EQ(error_of(o), dir + "/threads.json: field 'threads': must be from 1 to 1024, got 0");
}

TEST(Cli, AFileTrainWouldRefuseIsRefusedByInspectWithTheSameMessage) {
  const std::string dir = tmp_dir("far_pose");
  jobs::run_collect(small_collect(dir + "/c"));
  const data::DemoFileHeader header = data::read_demo_header(dir + "/c/demos.h5");
  std::vector<Episode> demos = data::read_demos(dir + "/c/demos.h5");
  demos[1].observations[3].robot.pose.x = 5.0;  // finite, but 5 m from the scene
  const std::string far = dir + "/far.h5";
  data::DemoWriter writer(far, header.env_args, header.limits, "");
  for (const Episode& e : demos) writer.add(e);
  writer.finish();
  const std::string expected = far + ": demo_1 step 3: observation: no point of the cloud lies in the image";
  std::string err;
  EXPECT_EQ(run_seil("inspect " + far, &err), 1);
  EXPECT_NE(err.find(expected), std::string::npos) << err;
  EXPECT_EQ(run_seil("train --data " + far + " --out " + dir + "/t --steps 1 --eval-episodes 0", &err), 1);
  EXPECT_NE(err.find(expected), std::string::npos) << err;
}

// eval --trace: one row per step, the state the policy saw and what it answered, which the
// next row's state follows.
TEST(Cli, EvalTraceHoldsEveryStepAndTheStatesFollowTheActions) {
  const std::string dir = tmp_dir("eval_trace");
  std::string err;
  ASSERT_EQ(run_seil("eval --policy random --task block_in_bowl --episodes 2 --seed 4 --trace --out " + dir, &err), 0)
      << err;
  const nlohmann::json summary = read_json(dir + "/summary.json");
  std::ifstream in(dir + "/trace.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "episode,seed,step,x_m,y_m,z_m,yaw_rad,opening,holding,p_open,dx_m,dy_m,dz_m,dyaw_rad");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    ASSERT_EQ(row.size(), 14u) << line;
    rows.push_back(row);
  }
  const int steps = summary["per_episode"][0]["steps"].get<int>() + summary["per_episode"][1]["steps"].get<int>();
  ASSERT_EQ(static_cast<int>(rows.size()), steps);
  int followed = 0, pairs = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int episode = static_cast<int>(rows[i][0]);
    EXPECT_EQ(rows[i][1], summary["per_episode"][episode]["seed"].get<double>());
    EXPECT_LE(std::abs(rows[i][10]), 0.02 + 1e-9);  // random actions stay within one action's size
    if (i + 1 == rows.size() || rows[i + 1][0] != rows[i][0]) continue;
    EXPECT_EQ(rows[i + 1][2], rows[i][2] + 1);
    ++pairs;
    // Where nothing blocks it and the workspace does not clip, the gripper lands on the target.
    followed += std::abs(rows[i + 1][3] - rows[i][3] - rows[i][10]) < 0.003 &&
                std::abs(rows[i + 1][4] - rows[i][4] - rows[i][11]) < 0.003;
  }
  EXPECT_GT(followed, pairs * 7 / 10) << followed << " of " << pairs;
}

TEST(Cli, EvalMaxStepsEndsEveryFailedEpisodeAtTheGivenLimit) {
  const std::string dir = tmp_dir("eval_max_steps");
  std::string err;
  // Random actions almost never solve a task: every episode runs to the limit.
  ASSERT_EQ(run_seil("eval --policy random --task shoe_packing --episodes 3 --seed 4 --max-steps 7 --out " + dir, &err),
            0)
      << err;
  const nlohmann::json summary = read_json(dir + "/summary.json");
  for (const auto& e : summary["per_episode"]) {
    if (!e["success"].get<bool>()) {
      EXPECT_EQ(e["steps"].get<int>(), 7);
    }
    EXPECT_LE(e["steps"].get<int>(), 7);
  }
  EXPECT_EQ(read_json(dir + "/config.json")["max_steps"].get<int>(), 7);
  // Without the flag the task's own limit holds, and is recorded.
  ASSERT_EQ(run_seil("eval --policy random --task shoe_packing --episodes 1 --seed 4 --out " + dir + "_task", &err), 0)
      << err;
  EXPECT_EQ(read_json(dir + "_task/config.json")["max_steps"].get<int>(), 100);
}

TEST(Cli, EveryIntegerFlagIsRangeChecked) {
  const std::string dir = tmp_dir("int_flags");
  std::string err;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"collect --out " + dir + "/c --episodes 99999999999", "--episodes: expected an integer from 1 to 2147483647"},
      {"collect --out " + dir + "/c --max-attempts -3", "--max-attempts: must be at least 0, got -3"},
      {"collect --out " + dir + "/c --camera-resolution 4096", "--camera-resolution: must be from 16 to 2048"},
      {"collect --out " + dir + "/c --workers 5000", "--workers: must be from 0 to 1024, got 5000"},
      {"eval --policy random --task block_in_bowl --out " + dir + "/e --episodes 0", "--episodes: must be at least 1"},
      {"eval --policy random --task block_in_bowl --out " + dir + "/e --max-steps -1", "--max-steps: must be from 0"},
      {"experiment --grid g.json --out " + dir + "/x --parallel 0", "--parallel: must be at least 1, got 0"},
      {"experiment --grid g.json --out " + dir + "/x --limit 1.5", "--limit: expected an integer from 1"},
      {"inspect --data d.h5 --out " + dir + "/i --step -1", "--step: must be at least 0, got -1"},
      {"bench --out " + dir + "/b --threads 0", "--threads: must be from 1 to 1024, got 0"},
      {"train --data d.h5 --out " + dir + "/t --steps 1e3", "--steps: expected an integer from 1 to 2147483647"},
  };
  for (const auto& [args, message] : cases) {
    EXPECT_NE(run_seil(args, &err), 0) << args;
    EXPECT_NE(err.find(message), std::string::npos) << args << ": " << err;
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Cli, OutOfRangeFlagsAndFilesAreOneLineErrorsThatWriteNothing) {
  const std::string dir = tmp_dir("ranges");
  std::string err;
  // A 64-bit seed that does not fit is refused, not saturated or wrapped.
  for (const std::string seed : {"-1", "99999999999999999999999", "18446744073709551616", "1e3"}) {
    EXPECT_NE(run_seil("collect --task block_in_bowl --episodes 1 --seed '" + seed + "' --out " + dir + "/c", &err), 0)
        << seed;
    EXPECT_NE(err.find("--seed"), std::string::npos) << err;
    EXPECT_NE(err.find("decimal integer from 0 to 18446744073709551615, got " + seed), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir + "/c"));
  }
  EXPECT_NE(run_seil("train --data " + dir + "/none.h5 --out " + dir + "/t --steps -5", &err), 0);
  EXPECT_NE(err.find("--steps: must be at least 1, got -5"), std::string::npos) << err;
  EXPECT_NE(run_seil("eval --policy random --task block_in_bowl --episodes 2x --out " + dir + "/e2", &err), 0);
  EXPECT_NE(err.find("--episodes"), std::string::npos) << err;
  EXPECT_EQ(run_seil("eval --checkpoint " + dir + "/x.ckpt --device foo --episodes 1 --out " + dir + "/e", &err), 1);
  EXPECT_NE(err.find("unknown device 'foo'"), std::string::npos) << err;
  EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
  // A missing --data fails before the output folder is made.
  EXPECT_EQ(run_seil("train --data " + dir + "/none.h5 --out " + dir + "/t", &err), 1);
  EXPECT_NE(err.find(dir + "/none.h5"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/t"));
  // More demonstrations than the file holds.
  jobs::run_collect(small_collect(dir + "/two"));
  // (Flags that keep any regression short: it would train one step, not hang the suite.)
  const std::string quick = " --steps 1 --eval-every 1 --eval-episodes 0";
  EXPECT_EQ(run_seil("train --data " + dir + "/two/demos.h5 --demos 3 --out " + dir + "/t3" + quick, &err), 1);
  EXPECT_NE(err.find("--demos 3 but the file holds 2 demonstrations"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/t3"));
  // `seil run` into a folder whose demonstrations are not the ones it asks for: another
  // task, count or seed, each alone (the folder holds 2 of block_stacking from seed 5).
  fs::create_directories(dir + "/run");
  fs::copy(dir + "/two", dir + "/run/collect", fs::copy_options::recursive);
  const std::string quick_run = " --steps 1 --eval-episodes 1 --out " + dir + "/run";
  for (const char* flags : {"--task block_in_bowl --demos 2 --seed 5", "--task block_stacking --demos 3 --seed 5",
                            "--task block_stacking --demos 2 --seed 6"}) {
    EXPECT_EQ(run_seil(std::string("run ") + flags + quick_run, &err), 1) << flags;
    EXPECT_NE(err.find("holds 2 demonstrations of block_stacking from seed 5, not the "), std::string::npos)
        << flags << ": " << err;
    EXPECT_FALSE(fs::exists(dir + "/run/train")) << flags;
  }
  EXPECT_EQ(run_seil("run --method dqn --demos 1 --steps 1 --eval-episodes 1 --out " + dir + "/run2", &err), 1);
  EXPECT_NE(err.find("unknown method 'dqn'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/run2"));
}

// The simulator as a robot, from the command line: record, import, train, evaluate.
TEST(Cli, ARecordedSimulatedEpisodeImportsTrainsAndEvaluates) {
  const std::string dir = tmp_dir("record_import");
  std::string err;
  ASSERT_EQ(run_seil("collect --task block_in_bowl --episodes 1 --seed 3 --camera-resolution 64 --out " + dir +
                         "/collect --record " + dir + "/recording",
                     &err),
            0)
      << err;
  const std::string rec = dir + "/recording";
  ASSERT_EQ(run_seil("import --recording " + rec + " --cameras " + rec + "/cameras.json --workspace " + rec +
                         "/workspace.json --out " + dir + "/imported",
                     &err),
            0)
      << err;
  EXPECT_EQ(read_json(dir + "/imported/summary.json")["episodes"], 1);
  ASSERT_EQ(run_seil("train --data " + dir + "/imported/demos.h5 --out " + dir +
                         "/train --steps 2 --eval-every 2 --eval-episodes 1",
                     &err),
            0)
      << err;
  ASSERT_EQ(
      run_seil("eval --checkpoint " + dir + "/train/last.ckpt --episodes 1 --seed 9 --out " + dir + "/eval", &err), 0)
      << err;
  EXPECT_EQ(read_json(dir + "/eval/summary.json")["episodes"], 1);
  // A sensor model with a bad field is refused before anything is written.
  std::ofstream(dir + "/model.json") << R"({"edge_dropout": 2})";
  EXPECT_EQ(run_seil("collect --task block_in_bowl --episodes 1 --out " + dir + "/c2 --record " + dir +
                         "/r2 --sensor-model " + dir + "/model.json",
                     &err),
            1);
  EXPECT_NE(err.find(dir + "/model.json: field 'edge_dropout': expected a number from 0 to 1, got 2"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir + "/r2"));
  EXPECT_FALSE(fs::exists(dir + "/c2/demos.h5"));
}

TEST(Cli, UnknownTaskIsOneLineAndNonZeroExit) {
  std::string err;
  EXPECT_NE(run_seil("collect --task block_juggling --out " + tmp_dir("cli") + "/x", &err), 0);
  EXPECT_NE(err.find("block_juggling"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(Cli, InspectOfMissingTruncatedOrForeignFileNamesTheFile) {
  const std::string dir = tmp_dir("inspect");
  std::string err;
  EXPECT_NE(run_seil("inspect " + dir + "/missing.h5", &err), 0);
  EXPECT_NE(err.find("missing.h5"), std::string::npos) << err;

  jobs::run_collect(small_collect(dir + "/good"));
  const std::string good = read_bytes(dir + "/good/demos.h5");
  std::ofstream(dir + "/truncated.h5", std::ios::binary) << good.substr(0, good.size() / 3);
  EXPECT_NE(run_seil("inspect " + dir + "/truncated.h5", &err), 0);
  EXPECT_NE(err.find("truncated.h5"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

  std::ofstream(dir + "/text.h5") << "not a dataset\n";
  EXPECT_NE(run_seil("inspect " + dir + "/text.h5", &err), 0);
  EXPECT_NE(err.find("text.h5"), std::string::npos) << err;

  EXPECT_EQ(run_seil("inspect " + dir + "/good/demos.h5", &err), 0) << err;
}

// A file without a checksum: inspect (every reader) refuses it naming `seil upgrade`, which
// writes a checksummed copy that inspect then summarises.
TEST(Cli, UpgradeRewritesAFileThatInspectRefusesForItsMissingChecksum) {
  const std::string dir = tmp_dir("upgrade");
  const std::string old_file = std::string(SEIL_SOURCE_DIR) + "/fuzz/corpus/demo_file/block_in_bowl_32px.h5";
  std::string err;
  EXPECT_EQ(run_seil("inspect " + old_file, &err), 1);
  EXPECT_NE(err.find("has no checksum"), std::string::npos) << err;
  EXPECT_NE(err.find("`seil upgrade " + old_file + " NEW.h5`"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

  EXPECT_EQ(run_seil_output("upgrade " + old_file + " " + dir + "/demos.h5", &err), 0) << err;
  EXPECT_EQ(
      err, "wrote " + dir + "/demos.h5: 1 demonstration, 29 samples, checksummed (" + old_file + " had no checksum)\n");
  EXPECT_EQ(run_seil_output("inspect " + dir + "/demos.h5", &err), 0) << err;
  EXPECT_NE(err.find("checksum: CRC-32 of the whole file matches"), std::string::npos) << err;
  EXPECT_EQ(run_seil_output("upgrade " + dir + "/demos.h5 " + dir + "/demos.h5", &err), 0) << err;
  EXPECT_EQ(err, dir + "/demos.h5: has a checksum already; left as it is\n");

  EXPECT_NE(run_seil_output("upgrade " + old_file, &err), 0);  // OUT is required
  EXPECT_NE(err.find("out"), std::string::npos) << err;
  EXPECT_EQ(run_seil_output("upgrade " + dir + "/missing.h5 " + dir + "/x.h5", &err), 1);
  EXPECT_NE(err.find(dir + "/missing.h5: "), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.h5"));
}

TEST(Inspect, DrawsTheStepsSamplesAndRejectsBadIndices) {
  const std::string dir = tmp_dir("inspect_step");
  jobs::run_collect(small_collect(dir + "/demos"));
  jobs::InspectStepOptions o;
  o.data = dir + "/demos/demos.h5";
  o.episode = 1;
  o.step = 2;
  o.out = dir + "/pictures";
  const nlohmann::json summary = jobs::inspect_step(o);
  EXPECT_EQ(summary["samples_of_step"], 5);  // the expert pair and n = 4 TS samples
  EXPECT_TRUE(fs::exists(o.out + "/observation.png"));
  EXPECT_TRUE(fs::exists(o.out + "/sheet.png"));
  int ts = 0, rotated = 0;
  for (const auto& entry : fs::directory_iterator(o.out)) {
    const std::string name = entry.path().filename().string();
    ts += name.rfind("ts_", 0) == 0;
    rotated += name.rfind("rotated_", 0) == 0;
  }
  EXPECT_EQ(ts, 4);
  EXPECT_EQ(rotated, o.rotations);
  EXPECT_EQ(read_json(o.out + "/index.json").size(), 5u + o.rotations);
  // The pictures show the step's own observation: drawn again from the demonstration (the
  // projection of its fused cloud, its expert action), pixel for pixel; the sheet's first
  // picture is that one (inside a 6-pixel white margin), and the quarter turn is that image turned.
  ActionLimits limits;
  const Episode episode = data::read_demo(o.data, o.episode, &limits);
  const Observation& obs = episode.observations[o.step];
  const data::BufferConfig config;
  const ObservationImage image = obs::project(fuse_frames(obs.frames, config.fusion), obs.robot, config.observation);
  const float max_depth = static_cast<float>(obs.robot.pose.z + 0.02);
  RgbImage expected = viz::observation_picture(image, 3, max_depth);
  viz::draw_action(&expected, normalize(episode.actions[o.step], limits), obs.robot.holding);
  const RgbImage shown = imageio::read_png(o.out + "/observation.png");
  ASSERT_EQ(shown.width, expected.width);
  ASSERT_EQ(shown.height, expected.height);
  EXPECT_EQ(shown.rgb, expected.rgb);
  const RgbImage sheet = imageio::read_png(o.out + "/sheet.png");
  ASSERT_GE(sheet.width, shown.width + 12);
  ASSERT_GE(sheet.height, shown.height + 12);
  for (int r = 0; r < shown.height; ++r) {
    ASSERT_TRUE(std::equal(shown.pixel(r, 0), shown.pixel(r, 0) + 3 * shown.width, sheet.pixel(r + 6, 6)))
        << "row " << r;
  }
  EXPECT_EQ(std::count(sheet.pixel(0, 0), sheet.pixel(6, 0), 255), 6 * 3 * sheet.width);  // the margin is white
  RgbImage turned = viz::observation_picture(augment::rotate_image(image, M_PI / 2), 3, max_depth);
  viz::draw_action(
      &turned, augment::rotate_action(normalize(episode.actions[o.step], limits), M_PI / 2, config.rotation.out_of_box),
      obs.robot.holding);
  EXPECT_EQ(imageio::read_png(o.out + "/rotated_00.png").rgb, turned.rgb);
  o.episode = 2;
  EXPECT_THROW(jobs::inspect_step(o), Error);
  o.episode = 0;
  o.step = 1000;
  EXPECT_THROW(jobs::inspect_step(o), Error);
}

TEST(Inspect, ACheckpointsFitCoversTheDemonstrationsItsRunTrainedOn) {
  const std::string dir = tmp_dir("inspect_fit");
  jobs::run_collect(small_collect(dir + "/demos"));
  // A tiny CNN run on the first of the two demonstrations.
  std::ofstream(dir + "/tiny.json") << R"({"steps": 2, "batch_size": 4, "eval_episodes": 0, "log_every": 1,
      "policy": {"input_size": 32, "n_hidden": 8}, "buffer": {"observation": {"size_px": 32}}})";
  jobs::TrainOptions train;
  train.data = dir + "/demos/demos.h5";
  train.method = "cnn_bc";
  train.config_file = dir + "/tiny.json";
  train.demos = 1;
  train.out = dir + "/run";
  jobs::run_train(train);
  const std::size_t first_steps = data::read_demo(train.data, 0).num_steps();
  const std::size_t both_steps = first_steps + data::read_demo(train.data, 1).num_steps();
  jobs::InspectFitOptions o;
  o.checkpoint = dir + "/run/last.ckpt";
  nlohmann::json fit = jobs::inspect_fit(o);  // the run's config.json: 1 demonstration
  EXPECT_EQ(fit["demos"], 1);
  EXPECT_EQ(fit["samples"], first_steps);
  EXPECT_EQ(fit["data"], train.data);
  EXPECT_EQ(fit["step"], 2);
  ASSERT_EQ(fit["dims"].size(), 5u);
  double sum = 0.0;
  for (const auto& d : fit["dims"]) {
    EXPECT_GE(d["mse"].get<double>(), 0.0);
    sum += d["mse"].get<double>();
  }
  EXPECT_NEAR(fit["mse"].get<double>(), sum / 5, 1e-12);
  EXPECT_NE(jobs::describe_fit(fit).find("p_open"), std::string::npos);
  o.demos = 2;
  EXPECT_EQ(jobs::inspect_fit(o)["samples"], both_steps);
  o.demos = 3;
  try {
    jobs::inspect_fit(o);
    ADD_FAILURE() << "no error for --demos 3 of a 2-demonstration file";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), train.data + ": --demos 3 but the file holds 2 demonstrations");
  }
  std::string err;
  EXPECT_EQ(run_seil("inspect --checkpoint " + dir + "/missing.ckpt", &err), 1);
  EXPECT_NE(err.find(dir + "/missing.ckpt"), std::string::npos) << err;
  EXPECT_EQ(run_seil("inspect --checkpoint " + o.checkpoint + " --out " + dir + "/pictures", &err), 1);
  EXPECT_FALSE(fs::exists(dir + "/pictures"));
}

TEST(Cli, InterruptedCollectLeavesNoFilePosingAsComplete) {
  const std::string out = tmp_dir("interrupt");
  const std::string script =
      "(" + std::string(SEIL_BINARY) + " collect --task block_stacking --episodes 200 --out " + out + " >/dev/null 2>" +
      out + "/stderr.txt & pid=$!; sleep 2; kill -INT $pid; wait $pid;" + " echo $? > " + out + "/status.txt)";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_NE(std::stoi(read_bytes(out + "/status.txt")), 0);
  EXPECT_NE(read_bytes(out + "/stderr.txt").find("interrupted"), std::string::npos) << read_bytes(out + "/stderr.txt");
  EXPECT_FALSE(fs::exists(out + "/demos.h5"));
  EXPECT_FALSE(fs::exists(out + "/demos.h5.partial"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
}

// `seil bench --quick` writes every figure of docs/performance.md with a positive value (it
// checks that each measurement runs; no timing is asserted).
TEST(Bench, QuickWritesEveryFigure) {
  const std::string out = tmp_dir("bench");
  std::string err;
  ASSERT_EQ(run_seil("bench --quick --out " + out, &err), 0) << err;
  const nlohmann::json s = read_json(out + "/summary.json");
  for (const char* key : {"env_steps_per_s", "observation_ms", "projection_ms", "simulated_observation_ms",
                          "ts_transition_ms", "augment_ms", "batch_ms", "threads", "capture_ms"}) {
    ASSERT_TRUE(s.contains(key)) << key;
    EXPECT_GT(s[key].get<double>(), 0.0) << key;
  }
  const std::map<std::string, std::vector<std::string>> groups = {
      {"train_step_ms", {"seil_paper_b128", "seil_paper_b32", "seil_cpu", "cnn_paper_b128", "cnn_cpu", "implicit_cpu"}},
      {"train_step_ms_fp32", {"seil_paper_b128", "seil_cpu"}},
      {"inference_ms", {"seil_paper", "seil_cpu", "cnn_paper"}},
      {"inference_ms_fp32", {"seil_paper", "seil_cpu", "cnn_paper"}},
      {"peak_rss_mb", {"cpu", "paper"}},
  };
  for (const auto& [group, keys] : groups) {
    ASSERT_TRUE(s.contains(group)) << group;
    EXPECT_EQ(s[group].size(), keys.size()) << group;
    for (const std::string& key : keys) EXPECT_GT(s[group].value(key, 0.0), 0.0) << group << "/" << key;
  }
  EXPECT_EQ(s["device"], "cpu");
  EXPECT_EQ(s["threads"], 2);
  EXPECT_TRUE(s["quick"].get<bool>());
  EXPECT_FALSE(s["libtorch"].get<std::string>().empty());
  // The processor is named, since figures compare only on the same one.
  EXPECT_NE(s["cpu"].get<std::string>().find("logical CPUs"), std::string::npos) << s["cpu"];
  EXPECT_TRUE(s["cpu_extensions"].is_array());
  EXPECT_NE(read_bytes(out + "/comparison.md").find("cpu: "), std::string::npos);
  // Whether bf16 ran on its units or was emulated, said where the figures are read.
  const bool units = has_bf16_units(read_cpu_info());
  EXPECT_EQ(s["bf16_units"].get<bool>(), units);
  EXPECT_EQ(read_bytes(out + "/comparison.md").find("oneDNN emulates bf16") != std::string::npos, !units);
  EXPECT_EQ(read_json(out + "/config.json")["command"], "bench");
  std::ifstream md(out + "/comparison.md");
  const std::string table((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(table.find("train_step_ms/seil_paper_b128"), std::string::npos) << table;
  // The figures order as their work does: --quick keeps these sizes (its training batches are
  // all 4, so seil_paper_b128 and _b32 are not compared), each a single-threaded kernel whose
  // work ratio is 2x or more, timed as a median of repetitions, so that noise cannot swap them.
  const auto ms = [&](const char* path) { return s.at(nlohmann::json::json_pointer(path)).get<double>(); };
  EXPECT_GT(ms("/batch_ms"), ms("/augment_ms")) << "a batch of 128 samples costs more than one sample";
  EXPECT_GT(ms("/ts_transition_ms"), ms("/simulated_observation_ms")) << "TS with n = 4 costs more than n = 1";
  EXPECT_GT(ms("/observation_ms"), ms("/projection_ms")) << "fusion and projection cost more than the projection";
  EXPECT_EQ(perf::inconsistent_figures(s), std::vector<std::string>{});  // the bench's own check agrees
  // Google Benchmark's report of every repetition, under the summary's names.
  const nlohmann::json report = read_json(out + "/benchmark.json");
  ASSERT_TRUE(report.contains("context") && report["benchmarks"].is_array()) << report.dump();
  for (const std::string figure : {"env_step_ms/", "observation_ms/", "train_step_ms/seil_paper_b128/"}) {
    EXPECT_TRUE(std::any_of(report["benchmarks"].begin(), report["benchmarks"].end(), [&](const nlohmann::json& b) {
      return b["run_name"].get<std::string>().rfind(figure, 0) == 0;
    })) << figure;
  }

  EXPECT_NE(run_seil("bench --quick --threads 0 --out " + out + "/bad", &err), 0);
  EXPECT_NE(err.find("--threads"), std::string::npos) << err;
  EXPECT_NE(run_seil("bench --quick --precision fp16 --out " + out + "/bad", &err), 0);
  EXPECT_NE(err.find("fp16"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out + "/bad"));
}

// Runs the seil binary; returns its stdout (the exit status in `code`).
std::string seil_output(const std::string& args, int* code) {
  const std::string out_file = std::string(SEIL_TEST_TMP) + "/apps_cli/stdout_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const int status = std::system((std::string(SEIL_BINARY) + " " + args + " >" + out_file + " 2>/dev/null").c_str());
  *code = WEXITSTATUS(status);
  return read_bytes(out_file);
}

TEST(Config, TheSettingsReferenceIsDocsConfigMdAndARunsSettingsPrintAsJson) {
  int code = -1;
  const std::string reference = seil_output("config --reference", &code);
  ASSERT_EQ(code, 0);
  // docs/config.md is this output: regenerate it with `./build/seil config --reference > docs/config.md`.
  EXPECT_EQ(read_bytes(std::string(SEIL_SOURCE_DIR) + "/docs/config.md"), reference);
  EXPECT_NE(reference.find("| `steps` | `3000` | `20000` | at least 1 | gradient steps |"), std::string::npos);
  EXPECT_NE(reference.find("| `cnn_bc` |"), std::string::npos);
  const nlohmann::json settings = nlohmann::json::parse(seil_output("config --method cnn_bc --protocol paper", &code));
  ASSERT_EQ(code, 0);
  EXPECT_EQ(settings["method"], "cnn_bc");
  EXPECT_EQ(settings["policy"]["architecture"], "cnn");
  EXPECT_EQ(settings["steps"], 20000);
  EXPECT_EQ(settings["buffer"]["transition_simulation"], false);
  std::string err;
  EXPECT_NE(run_seil("config --reference --method cnn_bc", &err), 0);
  EXPECT_NE(err.find("excludes"), std::string::npos) << err;
  EXPECT_NE(run_seil("config --method dqn", &err), 0);
  EXPECT_NE(err.find("dqn"), std::string::npos) << err;
}

}  // namespace
}  // namespace seil::app
