// What seil promises when things go wrong: a full disk stops a command with one line naming the
// file and the reason, removes the partial file and keeps every earlier one; a command killed
// at any moment and run again ends where an uninterrupted run ends; two processes never write
// into one folder at once.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "checkpoint_weights.h"
#include "command_runner.h"
#include "tiny_grid.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::read_text;

const std::string kSeil = SEIL_BINARY;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/apps_reliability/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string err_file(const std::string& dir) { return dir + ".stderr"; }

CommandResult run(const std::string& dir, const std::string& command) {
  return test::run_shell(command, err_file(dir));
}

// Every file under `dir` whose name ends in ".partial".
std::vector<std::string> partial_files(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    if (f.path().extension() == ".partial") found.push_back(f.path().string());
  }
  return found;
}

bool namespaces_allowed() {
  static const bool allowed = std::system("unshare -rm true >/dev/null 2>&1") == 0;
  return allowed;
}

// Runs `command` with `dir` on a disk that has only `free_bytes` left: a tmpfs mounted over
// `dir` in a private mount namespace (unshare), holding a copy of dir's files and a filler; what
// the command leaves there is copied back into `dir`. Where the system allows no namespaces, a
// file size limit stands in (writes past `free_bytes` then fail with "File too large").
CommandResult run_with_free_space(const std::string& dir, long free_bytes, const std::string& command) {
  if (!namespaces_allowed()) {
    return run(dir, "trap '' XFSZ; prlimit --fsize=" + std::to_string(free_bytes) + " sh -c '" + command + "'");
  }
  const std::string stage = dir + ".stage";
  fs::remove_all(stage);
  fs::copy(dir, stage, fs::copy_options::recursive);
  const std::string inner = "mount -t tmpfs -o size=16m tmpfs " + dir + " && cp -a " + stage + "/. " + dir +
                            "/ && { dd if=/dev/zero of=" + dir + "/.filler bs=1M 2>/dev/null; truncate -s -" +
                            std::to_string(free_bytes) + " " + dir + "/.filler; } && { " + command +
                            "; }; rc=$?; rm -f " + dir + "/.filler; rm -rf " + stage + "; cp -a " + dir + " " + stage +
                            "; exit $rc";
  const CommandResult r = run(dir, "unshare -rm sh -c '" + inner + "'");
  fs::remove_all(dir);
  fs::rename(stage, dir);
  return r;
}

// The one line a failed command ends with, and that nothing crashed on the way.
void expect_clean_failure(const CommandResult& r, const std::string& file_prefix) {
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string last =
      r.err.substr(r.err.rfind("seil: error: ") == std::string::npos ? 0 : r.err.rfind("seil: error: "));
  EXPECT_EQ(last.rfind("seil: error: " + file_prefix, 0), 0u) << r.err;
  EXPECT_TRUE(last.find("No space left on device") != std::string::npos ||
              last.find("File too large") != std::string::npos)
      << r.err;
  EXPECT_EQ(last.find('\n'), last.size() - 1) << "one line: " << last;
}

const std::string kTinyCollect = " collect --task block_in_bowl --camera-resolution 32 --workers 1";

TEST(FullDisk, ACollectionFailsCleanlyAndKeepsTheEarlierFile) {
  const std::string dir = tmp_dir("collect");
  ASSERT_EQ(run(dir, kSeil + kTinyCollect + " --episodes 1 --out " + dir + "/d").status, 0);
  const std::string before = read_text(dir + "/d/demos.h5");
  const std::string config = read_text(dir + "/d/config.json");
  const CommandResult r = run_with_free_space(dir, 40'000, kSeil + kTinyCollect + " --episodes 3 --out " + dir + "/d");
  expect_clean_failure(r, dir + "/d/demos.h5.partial");
  EXPECT_EQ(read_text(dir + "/d/demos.h5"), before);
  EXPECT_EQ(read_text(dir + "/d/config.json"), config);
  EXPECT_TRUE(partial_files(dir).empty());
}

TEST(FullDisk, AVideoFailsCleanly) {
  const std::string dir = tmp_dir("video");
  const CommandResult r =
      run_with_free_space(dir, 150'000, kSeil + kTinyCollect + " --episodes 2 --video --out " + dir + "/d");
  expect_clean_failure(r, dir + "/d/videos/episode_");
  EXPECT_TRUE(partial_files(dir).empty());
  EXPECT_FALSE(fs::exists(dir + "/d/demos.h5"));
}

const std::string kTinyTrain = " train --method cnn_bc --eval-episodes 0 --eval-every 2 --config ";

void write_tiny_config(const std::string& path) {
  std::ofstream(path) << R"({"batch_size": 4, "precision": "fp32", "threads": 1, "policy": {"n_hidden": 4}})";
}

TEST(FullDisk, TrainingStopsCleanlyAndItsLastCheckpointStillResumes) {
  const std::string dir = tmp_dir("train");
  ASSERT_EQ(run(dir, kSeil + kTinyCollect + " --episodes 1 --out " + dir + "/d").status, 0);
  write_tiny_config(dir + "/cfg.json");
  const std::string train = kSeil + kTinyTrain + dir + "/cfg.json --data " + dir + "/d/demos.h5 --out " + dir + "/r";
  ASSERT_EQ(run(dir, train + " --steps 2").status, 0);
  const std::string checkpoint = read_text(dir + "/r/last.ckpt");
  const std::string summary = read_text(dir + "/r/summary.json");
  // Room for the metrics line, not for the next checkpoint (about 120 kB).
  const CommandResult r = run_with_free_space(dir, 20'000, train + " --steps 4");
  expect_clean_failure(r, dir + "/r/last.ckpt.partial");
  EXPECT_EQ(read_text(dir + "/r/last.ckpt"), checkpoint);
  EXPECT_EQ(read_text(dir + "/r/summary.json"), summary);
  EXPECT_TRUE(partial_files(dir).empty());
  // With room again, the same command resumes from the kept checkpoint.
  const CommandResult resumed = run(dir, train + " --steps 4");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming from " + dir + "/r/last.ckpt at step 2"), std::string::npos) << resumed.err;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir + "/r/summary.json"))["steps"], 4);
}

TEST(FullDisk, PicturesFailCleanly) {
  const std::string dir = tmp_dir("pictures");
  ASSERT_EQ(run(dir, kSeil + kTinyCollect + " --episodes 1 --out " + dir + "/d").status, 0);
  const CommandResult r =
      run_with_free_space(dir, 20'000, kSeil + " inspect --data " + dir + "/d/demos.h5 --out " + dir + "/p");
  expect_clean_failure(r, dir + "/p/");
  EXPECT_NE(r.err.find(".png.partial"), std::string::npos) << r.err;
  EXPECT_TRUE(partial_files(dir).empty());
}

TEST(FullDisk, GridResultsFailCleanlyAndTheEarlierOnesStay) {
  const std::string dir = tmp_dir("grid");
  const std::string experiment =
      kSeil + " experiment --grid " + test::write_tiny_grid(dir, 4, 1, 1) + " --out " + dir + "/e";
  ASSERT_EQ(run(dir, experiment).status, 0) << read_text(err_file(dir));
  const std::string csv = read_text(dir + "/e/results.csv");
  const CommandResult r = run_with_free_space(dir, 0, experiment + " --aggregate-only");
  expect_clean_failure(r, dir + "/e/");
  EXPECT_EQ(read_text(dir + "/e/results.csv"), csv);
  EXPECT_TRUE(partial_files(dir).empty());
}

// ---- killed at any moment ----

// Runs `command` to the end `kills` times, each time SIGKILLed after a random share of
// `duration_s`, then once uninterrupted; returns the last run's result.
CommandResult run_killing(const std::string& dir, const std::string& command, double duration_s, int kills,
                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> moment(0.05, 0.95);
  for (int k = 0; k < kills; ++k) {
    const double at = moment(rng) * duration_s;
    const pid_t pid = test::start_shell(command, dir + ".log");
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    const int status = test::kill_now(pid);
    EXPECT_TRUE(status == 128 + SIGKILL || status == 0) << "kill " << k << " at " << at << " s: " << status;
  }
  return run(dir, command);
}

double seconds_of(const std::function<void()>& f) {
  const auto t = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

TEST(KilledAtAnyMoment, ACollectionRunAgainWritesTheSameFile) {
  const std::string dir = tmp_dir("kill_collect");
  const std::string collect = kSeil + kTinyCollect + " --episodes 4";
  const double duration = seconds_of([&] { ASSERT_EQ(run(dir, collect + " --out " + dir + "/whole").status, 0); });
  const CommandResult r = run_killing(dir, collect + " --out " + dir + "/parts", duration, 3, 1);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(dir + "/parts/demos.h5"), read_text(dir + "/whole/demos.h5"));
  EXPECT_TRUE(partial_files(dir).empty());
}

TEST(KilledAtAnyMoment, TrainingRunAgainEndsWithTheSameWeights) {
  const std::string dir = tmp_dir("kill_train");
  ASSERT_EQ(run(dir, kSeil + kTinyCollect + " --episodes 1 --out " + dir + "/d").status, 0);
  write_tiny_config(dir + "/cfg.json");
  const std::string train = kSeil + " train --method cnn_bc --eval-episodes 1 --eval-every 40 --steps 400 --config " +
                            dir + "/cfg.json --data " + dir + "/d/demos.h5 --out ";
  const double duration = seconds_of([&] { ASSERT_EQ(run(dir, train + dir + "/whole").status, 0); });
  const CommandResult r = run_killing(dir, train + dir + "/parts", duration, 3, 2);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(torch::equal(test::flat_weights(dir + "/parts/last.ckpt"), test::flat_weights(dir + "/whole/last.ckpt")));
  EXPECT_TRUE(torch::equal(test::flat_weights(dir + "/parts/best.ckpt"), test::flat_weights(dir + "/whole/best.ckpt")));
  const nlohmann::json whole = nlohmann::json::parse(read_text(dir + "/whole/summary.json"));
  const nlohmann::json parts = nlohmann::json::parse(read_text(dir + "/parts/summary.json"));
  for (const char* key : {"steps", "best_step", "best_success_rate", "evals"}) {
    EXPECT_EQ(parts[key], whole[key]) << key;
  }
  EXPECT_TRUE(partial_files(dir).empty());
}

TEST(KilledAtAnyMoment, AnExperimentRunAgainGivesTheSameResults) {
  const std::string dir = tmp_dir("kill_experiment");
  const std::string grid = test::write_tiny_grid(dir, 200, 50, 1);
  const std::string experiment = kSeil + " experiment --grid " + grid + " --out ";
  const double duration = seconds_of([&] { ASSERT_EQ(run(dir, experiment + dir + "/whole").status, 0); });
  const CommandResult r = run_killing(dir, experiment + dir + "/parts", duration, 3, 3);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::results_without_times(dir + "/parts/results.csv"),
            test::results_without_times(dir + "/whole/results.csv"));
  EXPECT_TRUE(partial_files(dir).empty());
}

// ---- one process per folder ----

TEST(OneProcessPerFolder, ASecondTrainingIsRefusedAndAKilledOnesLockIsTakenOver) {
  const std::string dir = tmp_dir("lock");
  ASSERT_EQ(run(dir, kSeil + kTinyCollect + " --episodes 1 --out " + dir + "/d").status, 0);
  write_tiny_config(dir + "/cfg.json");
  const std::string train = kSeil + " train --method cnn_bc --eval-episodes 0 --eval-every 100 --config " + dir +
                            "/cfg.json --data " + dir + "/d/demos.h5 --out " + dir + "/r";
  const pid_t first = test::start_shell(train + " --steps 1000000", dir + ".first.log");
  // The first holds the folder once its first checkpoint is written.
  for (int i = 0; i < 300 && !fs::exists(dir + "/r/last.ckpt"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(dir + "/r/last.ckpt")) << read_text(dir + ".first.log");
  const CommandResult second = run(dir, train + " --steps 1000000");
  EXPECT_EQ(second.status, 1);
  EXPECT_NE(second.err.find("seil: error: " + dir + "/r: in use by pid " + std::to_string(first) + " (seil train)"),
            std::string::npos)
      << second.err;
  test::kill_now(first);
  // The killed process's lock file is still there; the next process takes it over.
  ASSERT_TRUE(fs::exists(dir + "/r/seil.lock"));
  const CommandResult third = run(dir, train + " --steps 200");
  EXPECT_EQ(third.status, 0) << third.err;
}

}  // namespace
}  // namespace seil
