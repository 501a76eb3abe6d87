// `seil experiment` as a user meets it: a tiny grid runs, is interrupted, resumes without
// redoing finished work, and aggregates into its table, CSV and plots.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "tiny_grid.h"

namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/apps_experiment/" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Starts `seil experiment --grid GRID --out OUT ARGS`, output to OUT.log; returns its pid.
pid_t start_experiment(const std::string& grid, const std::string& out, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {SEIL_BINARY, "experiment", "--grid", grid, "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  const std::string log = out + ".log";
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "a");
    dup2(fileno(f), 1);
    dup2(fileno(f), 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run_experiment(const std::string& grid, const std::string& out, const std::vector<std::string>& extra = {}) {
  return wait_exit(start_experiment(grid, out, extra));
}

using seil::test::write_tiny_grid;

TEST(Experiment, RunsResumesWithoutRedoingFinishedRunsAndAggregates) {
  const std::string dir = tmp_dir("limit");
  const std::string grid = write_tiny_grid(dir, 4, 2, 1);
  const std::string out = dir + "/exp";
  // This invocation may start only one run: the other stays pending.
  ASSERT_EQ(run_experiment(grid, out, {"--limit", "1"}), 0) << read_text(out + ".log");
  const std::string first = out + "/runs/block_in_bowl/cnn_bc/demos1/seed0/summary.json";
  ASSERT_TRUE(fs::exists(first)) << read_text(out + ".log");
  EXPECT_FALSE(fs::exists(out + "/runs/block_in_bowl/cnn_bc/demos1/seed1/summary.json"));
  EXPECT_NE(read_text(out + "/results.csv").find(",pending,"), std::string::npos);
  const auto first_time = fs::last_write_time(first);

  ASSERT_EQ(run_experiment(grid, out), 0) << read_text(out + ".log");
  EXPECT_EQ(fs::last_write_time(first), first_time);  // not run again
  EXPECT_NE(read_text(out + ".log").find("1 finished before, 0 reused from other experiments, 1 to run now"),
            std::string::npos);
  // Progress: each finished run with its time, the count and an estimate of what is left.
  EXPECT_NE(read_text(out + ".log").find("finished runs/block_in_bowl/cnn_bc/demos1/seed1 in "), std::string::npos);
  EXPECT_NE(read_text(out + ".log").find("(1/1 of this invocation's jobs; about 0.0 h left)"), std::string::npos)
      << read_text(out + ".log");
  const std::string csv = read_text(out + "/results.csv");
  EXPECT_EQ(csv.find(",pending,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("block_in_bowl,cnn_bc,cnn_bc,1,1,done,4,4,"), std::string::npos) << csv;
  // The table has the method's row and the task's column; the plots exist and are PNGs.
  const std::string table = read_text(out + "/table.md");
  EXPECT_NE(table.find("| method | block_in_bowl 1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| cnn_bc | "), std::string::npos) << table;
  EXPECT_NE(table.find("The paper's Table I for the same cells"), std::string::npos) << table;
  EXPECT_NE(table.find("| cnn_bc | 19.0 |"), std::string::npos) << table;
  int pngs = 0;
  for (const auto& f : fs::directory_iterator(out + "/plots")) {
    if (f.path().extension() == ".png" && read_text(f.path().string()).substr(1, 3) == "PNG") ++pngs;
  }
  EXPECT_GE(pngs, 2);
  // What the plots are drawn from: the cell's mean over its seeds, and its curve.
  const std::string cells = read_text(out + "/cells.csv");
  EXPECT_EQ(cells.substr(0, cells.find('\n')), "task,variant,demos,runs,finished,n,best_mean,best_se");
  EXPECT_NE(cells.find("\nblock_in_bowl,cnn_bc,1,2,2,2,"), std::string::npos) << cells;
  EXPECT_NE(read_text(out + "/curves.csv").find("\nblock_in_bowl,cnn_bc,1,4,"), std::string::npos)
      << read_text(out + "/curves.csv");
  const nlohmann::json summary = nlohmann::json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["finished"], 2);
  EXPECT_EQ(summary["plots"].size(), static_cast<std::size_t>(pngs));
  EXPECT_FALSE(summary.contains("plot_error")) << summary.dump();
  EXPECT_TRUE(fs::exists(out + "/grid.json"));

  // Nothing left: a third invocation runs nothing.
  ASSERT_EQ(run_experiment(grid, out), 0);
  EXPECT_NE(read_text(out + ".log").find("2 finished before, 0 reused from other experiments, 0 to run now"),
            std::string::npos);
  const nlohmann::json config = nlohmann::json::parse(read_text(out + "/config.json"));  // this invocation's options
  EXPECT_EQ(config["parallel"], 1);
  EXPECT_EQ(config["threads_per_run"], 1);
  EXPECT_EQ(config["grid"], grid);

  // Aggregating under a grid whose settings differ from the runs' is refused, and changes nothing.
  nlohmann::json other = nlohmann::json::parse(read_text(grid));
  other["config"]["lr"] = 0.5;
  const std::string other_grid = dir + "/other_grid.json";
  std::ofstream(other_grid) << other.dump();
  std::ofstream(out + "/plots/stale.png") << "left by an earlier grid";
  EXPECT_NE(run_experiment(other_grid, out, {"--aggregate-only"}), 0);
  EXPECT_NE(read_text(out + ".log").find("other settings than the grid now gives it (field 'lr')"), std::string::npos)
      << read_text(out + ".log");
  EXPECT_EQ(read_text(out + "/grid.json"), read_text(grid));
  // --status under that grid calls the runs neither done nor partial, and names the field.
  ASSERT_EQ(run_experiment(other_grid, out, {"--status"}), 0);
  EXPECT_NE(read_text(out + ".log").find("2 runs: 2 mismatch\n2 run folders were made with other settings"),
            std::string::npos)
      << read_text(out + ".log");
  EXPECT_NE(read_text(out + ".log").find("runs/block_in_bowl/cnn_bc/demos1/seed0 (field 'lr')"), std::string::npos);
  const std::string invocation = read_text(out + "/config.json");
  ASSERT_EQ(run_experiment(grid, out, {"--aggregate-only"}), 0);
  EXPECT_FALSE(fs::exists(out + "/plots/stale.png"));      // only this grid's plots
  EXPECT_EQ(read_text(out + "/config.json"), invocation);  // the invocation that ran the grid, kept

  // Without its plot script the experiment still aggregates, and says why it drew nothing.
  setenv("SEIL_PLOT_SCRIPT", "/nonexistent/plot_experiment.py", 1);
  const int code = run_experiment(grid, out, {"--aggregate-only"});
  unsetenv("SEIL_PLOT_SCRIPT");
  ASSERT_EQ(code, 0) << read_text(out + ".log");
  EXPECT_NE(read_text(out + ".log").find("no plots: /nonexistent/plot_experiment.py: the plot script is missing"),
            std::string::npos)
      << read_text(out + ".log");
  const nlohmann::json without = nlohmann::json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(without["plot_error"], "/nonexistent/plot_experiment.py: the plot script is missing");
  EXPECT_TRUE(without["plots"].empty());
  EXPECT_TRUE(fs::exists(out + "/results.csv"));
}

TEST(Experiment, AnInterruptedRunResumesFromItsCheckpoint) {
  const std::string dir = tmp_dir("interrupt");
  const std::string grid = write_tiny_grid(dir, 400, 10, 0);  // a checkpoint every 10 steps, no evaluations
  const std::string out = dir + "/exp";
  const std::string run = out + "/runs/block_in_bowl/cnn_bc/demos1/seed0";
  const pid_t pid = start_experiment(grid, out, {"--parallel", "1"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  int status = 0;
  bool exited = false;
  while (!fs::exists(run + "/last.ckpt") && std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;  // it should still be training
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(exited) << read_text(out + ".log");
  ASSERT_TRUE(fs::exists(run + "/last.ckpt")) << read_text(out + ".log");
  kill(pid, SIGTERM);
  EXPECT_NE(wait_exit(pid), 0);
  EXPECT_FALSE(fs::exists(run + "/summary.json"));
  EXPECT_NE(read_text(out + ".log").find("interrupted"), std::string::npos) << read_text(out + ".log");

  ASSERT_EQ(run_experiment(grid, out), 0) << read_text(out + ".log");
  EXPECT_NE(read_text(run + "/train.log").find("resuming from"), std::string::npos) << read_text(run + "/train.log");
  const nlohmann::json s = nlohmann::json::parse(read_text(run + "/summary.json"));
  EXPECT_EQ(s["steps"], 400);
}

TEST(Experiment, ARunWithoutACheckpointStartsAfreshLogAndAll) {
  // As on a fresh clone of a grid whose checkpoints were not committed: an earlier attempt
  // left its log, and the run now starts from step 0.
  const std::string dir = tmp_dir("afresh");
  const std::string grid = write_tiny_grid(dir, 4, 2, 1);
  const std::string out = dir + "/exp";
  const std::string run = out + "/runs/block_in_bowl/cnn_bc/demos1/seed0";
  fs::create_directories(run);
  std::ofstream(run + "/train.log") << "an earlier attempt's line\n";
  ASSERT_EQ(run_experiment(grid, out), 0) << read_text(out + ".log");
  const std::string log = read_text(run + "/train.log");
  EXPECT_EQ(log.find("an earlier attempt's line"), std::string::npos) << log;
  EXPECT_NE(log.find("buffer: "), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(run + "/summary.json"));
}

TEST(Experiment, AnotherFoldersFinishedRunIsCopiedNotTrainedAgain) {
  const std::string dir = tmp_dir("reuse");
  const std::string first = dir + "/first";
  ASSERT_EQ(run_experiment(write_tiny_grid(dir, 4, 2, 1), first), 0) << read_text(first + ".log");

  // The same CNN BC run under another name, and one with other settings.
  const std::string grid = dir + "/second.json";
  std::ofstream(grid) << nlohmann::json{{"tasks", {"block_in_bowl"}},
                                        {"variants",
                                         {{{"name", "baseline"}, {"method", "cnn_bc"}},
                                          {{"name", "slower"}, {"method", "cnn_bc"}, {"config", {{"lr", 1e-4}}}}}},
                                        {"demos", {1}},
                                        {"seeds", {0}},
                                        {"threads_per_run", 1},
                                        {"config",
                                         {{"steps", 4},
                                          {"batch_size", 4},
                                          {"eval_every", 2},
                                          {"eval_episodes", 1},
                                          {"precision", "fp32"},
                                          {"policy", {{"n_hidden", 4}}}}}};
  const std::string second = dir + "/second";
  ASSERT_EQ(run_experiment(grid, second, {"--reuse", first}), 0) << read_text(second + ".log");
  EXPECT_NE(read_text(second + ".log").find("0 finished before, 1 reused from other experiments, 1 to run now"),
            std::string::npos)
      << read_text(second + ".log");
  const std::string copied = second + "/runs/block_in_bowl/baseline/demos1/seed0";
  EXPECT_EQ(read_text(copied + "/summary.json"),
            read_text(first + "/runs/block_in_bowl/cnn_bc/demos1/seed0/summary.json"));
  EXPECT_TRUE(fs::exists(copied + "/reused.json"));
  EXPECT_FALSE(fs::exists(second + "/runs/block_in_bowl/slower/demos1/seed0/reused.json"));
  EXPECT_TRUE(fs::exists(second + "/runs/block_in_bowl/slower/demos1/seed0/summary.json"));
  EXPECT_NE(read_text(second + "/results.csv").find("block_in_bowl,baseline,cnn_bc,1,0,done,4,4,"), std::string::npos)
      << read_text(second + "/results.csv");

  // A folder that is no experiment is named, and nothing is written.
  EXPECT_EQ(run_experiment(grid, dir + "/third", {"--reuse", dir + "/nowhere"}), 1);
  EXPECT_NE(read_text(dir + "/third.log").find(dir + "/nowhere"), std::string::npos) << read_text(dir + "/third.log");
  EXPECT_FALSE(fs::exists(dir + "/third"));
}

// Whether any live process has `text` in its command line (a zombie has none).
bool process_running_with(const std::string& text) {
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = read_text(entry.path().string() + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(text) != std::string::npos) return true;
  }
  return false;
}

bool wait_for(const std::function<bool()>& condition, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// The first interrupt asks for a clean stop, which waits for the evaluation a run is in; a
// second stops the experiment at once and kills its run.
TEST(Experiment, ASecondInterruptStopsAtOnceAndKillsTheRun) {
  const std::string dir = tmp_dir("force");
  const std::string grid = dir + "/grid.json";
  // One step, then an evaluation of 20 episodes of a policy that fails them all (seconds).
  std::ofstream(grid) << nlohmann::json{{"tasks", {"block_in_bowl"}},
                                        {"methods", {"cnn_bc"}},
                                        {"demos", {1}},
                                        {"threads_per_run", 1},
                                        {"config",
                                         {{"steps", 2},
                                          {"log_every", 1},
                                          {"batch_size", 4},
                                          {"eval_every", 1},
                                          {"eval_episodes", 20},
                                          {"precision", "fp32"},
                                          {"policy", {{"n_hidden", 4}}}}}};
  const std::string out = dir + "/exp";
  const std::string run = out + "/runs/block_in_bowl/cnn_bc/demos1/seed0";
  const pid_t pid = start_experiment(grid, out, {});
  ASSERT_TRUE(wait_for([&] { return read_text(run + "/train.log").find("step 1/2") != std::string::npos; },
                       std::chrono::minutes(3)))
      << read_text(out + ".log");
  kill(pid, SIGTERM);
  ASSERT_TRUE(
      wait_for([&] { return read_text(out + ".log").find("stopping at the next safe point") != std::string::npos; },
               std::chrono::seconds(30)));
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 128 + SIGTERM) << read_text(out + ".log");
  EXPECT_NE(read_text(out + ".log").find("second interrupt: stopped at once"), std::string::npos)
      << read_text(out + ".log");
  EXPECT_TRUE(wait_for([&] { return !process_running_with(run); }, std::chrono::seconds(10)));
  EXPECT_FALSE(fs::exists(run + "/summary.json"));
}

TEST(Experiment, ABadGridFailsBeforeAnythingIsWritten) {
  const std::string dir = tmp_dir("bad");
  const std::string path = dir + "/grid.json";
  std::ofstream(path) << R"({"tasks": ["block_in_bowl"], "methods": ["seil"], "demos": [1],
                             "config": {"policy": {"n_hiden": 4}}})";
  EXPECT_EQ(run_experiment(path, dir + "/exp"), 1);
  EXPECT_NE(read_text(dir + "/exp.log").find("policy/n_hiden"), std::string::npos) << read_text(dir + "/exp.log");
  EXPECT_FALSE(fs::exists(dir + "/exp"));
}

}  // namespace
