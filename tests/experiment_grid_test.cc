#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "seil/core/error.h"
#include "seil/data/json_file.h"
#include "seil/experiment/grid.h"
#include "seil/experiment/results.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/experiment/" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string error_of(const nlohmann::json& j) {
  try {
    experiment::parse_grid(j, "grid.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentGrid, ExpandsTasksVariantsDemosAndSeedsIntoFolders) {
  const experiment::Grid g = experiment::parse_grid(nlohmann::json::parse(R"({
    "tasks": ["drawer_opening", "block_in_bowl"], "methods": ["seil", "cnn_bc"],
    "variants": [{"name": "seil_no_balancing", "method": "seil",
                  "config": {"buffer": {"ts": {"data_balancing": false}}}}],
    "demos": [1, 10], "seeds": [0, 1], "config": {"steps": 300}, "parallel": 2})"),
                                                    "grid.json");
  ASSERT_EQ(g.runs.size(), 2u * 3 * 2 * 2);
  EXPECT_EQ(g.parallel, 2);
  // Runs in the file's order; the table's task columns in the paper's.
  EXPECT_EQ(g.runs[0].dir, "runs/drawer_opening/seil/demos1/seed0");
  EXPECT_EQ(g.runs[1].dir, "runs/drawer_opening/seil/demos1/seed1");
  EXPECT_EQ(g.runs[0].data, "data/drawer_opening/seed0/demos.h5");
  EXPECT_EQ(g.tasks, (std::vector<std::string>{"block_in_bowl", "drawer_opening"}));
  EXPECT_EQ(g.variants, (std::vector<std::string>{"seil", "cnn_bc", "seil_no_balancing"}));
  // One demonstration set per (task, seed), large enough for the largest count.
  ASSERT_EQ(g.data.size(), 4u);
  for (const experiment::GridData& d : g.data) EXPECT_EQ(d.episodes, 10);
  // The method's own settings, then the grid's and the variant's on top; the seed per run.
  for (const experiment::GridRun& r : g.runs) {
    EXPECT_EQ(r.config.steps, 300);
    EXPECT_EQ(r.config.seed, r.seed);
    EXPECT_EQ(r.config.method, r.variant.method);
    EXPECT_EQ(r.config.buffer.transition_simulation, r.variant.method == "seil");
    EXPECT_EQ(r.config.buffer.ts.data_balancing, r.variant.name != "seil_no_balancing");
    EXPECT_EQ(r.config.policy.architecture,
              r.variant.method == "cnn_bc" ? nn::Architecture::kCnn : nn::Architecture::kEquivariant);
  }
}

TEST(ExperimentGrid, SubGridsInheritTheTopLevelAndOverlapsRunOnce) {
  const experiment::Grid g = experiment::parse_grid(nlohmann::json::parse(R"({
    "seeds": [0], "config": {"steps": 100},
    "grids": [{"tasks": ["block_in_bowl", "block_stacking"], "methods": ["seil"], "demos": [1, 10]},
              {"tasks": ["block_in_bowl"], "methods": ["seil", "equi_bc"], "demos": [1, 5]},
              {"tasks": ["drawer_opening"], "methods": ["seil"], "demos": [1], "config": {"eval_episodes": 3}}]})"),
                                                    "grid.json");
  // 4 from the first; the second adds seil 5, equi_bc 1 and 5 (seil 1 is already there).
  ASSERT_EQ(g.runs.size(), 8u);
  for (const experiment::GridRun& r : g.runs) EXPECT_EQ(r.config.steps, 100);
  EXPECT_EQ(g.runs[4].dir, "runs/block_in_bowl/seil/demos5/seed0");
  EXPECT_EQ(g.runs[7].dir, "runs/drawer_opening/seil/demos1/seed0");
  EXPECT_EQ(g.runs[7].config.eval_episodes, 3);
  EXPECT_NE(g.runs[0].config.eval_episodes, 3);
}

TEST(ExperimentGrid, MistakesNameTheFileAndTheField) {
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1}}, {"sedes", {0}}})
                .find("grid.json: unknown field 'sedes'"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1}}, {std::string(5000, 's'), 0}})
                .find("grid.json: unknown field '" + std::string(80, 's') + "... (5000 characters in all)'"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_juggling"}}, {"methods", {"seil"}}, {"demos", {1}}}).find("block_juggling"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"sail"}}, {"demos", {1}}}).find("sail"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {0}}}).find("demos"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}},
                      {"methods", {"seil"}},
                      {"demos", {1}},
                      {"config", {{"buffer", {{"ts", {{"balance", false}}}}}}}})
                .find("buffer/ts/balance"),
            std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"demos", {1}}}).find("'methods' or 'variants'"),
            std::string::npos);
  EXPECT_NE(
      error_of({{"tasks", {"block_in_bowl"}}, {"demos", {1}}, {"variants", {{{"name", "a/b"}, {"method", "seil"}}}}})
          .find("plain folder name"),
      std::string::npos);
  EXPECT_NE(
      error_of({{"tasks", {"block_in_bowl"}}, {"demos", {1}}, {"variants", {{{"name", "a,b"}, {"method", "seil"}}}}})
          .find("plain folder name"),
      std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1.5}}}).find("integers"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          {{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1}}, {"config", {{"precision", "bf61"}}}})
          .find("precision"),
      std::string::npos);
  EXPECT_NE(error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {4294967297LL}}})
                .find("up to 2147483647, got 4294967297"),
            std::string::npos);
  // Every run's settings within their ranges before anything runs.
  EXPECT_NE(
      error_of({{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1}}, {"config", {{"batch_size", 0}}}})
          .find("field 'batch_size': must be from 1 to 65536, got 0"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          {{"tasks", {"block_in_bowl"}}, {"methods", {"seil"}}, {"demos", {1}}, {"config", {{"eval_episodes", -5}}}})
          .find("field 'eval_episodes': must be at least 0, got -5"),
      std::string::npos);
  // The same folder from two sub-grids with different settings is ambiguous.
  EXPECT_NE(error_of(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "demos": [1], "methods": ["seil"],
      "grids": [{}, {"config": {"lr": 0.01}}]})"))
                .find("defined twice with different settings (lr)"),
            std::string::npos);
  EXPECT_NE(error_of(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "demos": [1], "methods": ["seil"],
      "grids": [{"parallel": 2}]})"))
                .find("top level"),
            std::string::npos);
}

// The grids docs/results.md reports, and the CUDA one no CPU machine runs, must stay valid as
// the settings change: a grid that fails to parse is found here, not on a leased GPU.
TEST(ExperimentGrid, EveryGridOfTheExperimentsFolderParses) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(SEIL_EXPERIMENTS_DIR)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const experiment::Grid g = experiment::read_grid(entry.path().string());
    EXPECT_FALSE(g.runs.empty()) << entry.path();
  }
  EXPECT_GE(files, 5);
  const experiment::Grid cuda = experiment::read_grid(std::string(SEIL_EXPERIMENTS_DIR) + "/table1_paper_cuda.json");
  ASSERT_EQ(cuda.runs.size(), 4u);
  for (const experiment::GridRun& run : cuda.runs) {
    EXPECT_EQ(run.config.device, "cuda");
    EXPECT_EQ(run.config.protocol, "paper");
    EXPECT_EQ(run.config.steps, 20000);
  }
  // The cpu protocol's per-task step budget: Shoe Packing trains 7,500 steps with every method
  // (its budget curve, docs/results.md), the other tasks the protocol's 3,000.
  const experiment::Grid full = experiment::read_grid(std::string(SEIL_EXPERIMENTS_DIR) + "/table1_full_cpu.json");
  EXPECT_EQ(full.runs.size(), 272u);
  int shoe_runs = 0;
  for (const experiment::GridRun& run : full.runs) {
    shoe_runs += run.task == "shoe_packing";
    EXPECT_EQ(run.config.steps, run.task == "shoe_packing" ? 7500 : 3000) << run.dir;
  }
  EXPECT_EQ(shoe_runs, 68);
}

TEST(ExperimentResults, MeanAndStandardErrorOnFixedValues) {
  const experiment::MeanSe m = experiment::mean_and_se({0.5, 0.7, 0.9});
  EXPECT_EQ(m.n, 3);
  EXPECT_NEAR(m.mean, 0.7, 1e-12);
  EXPECT_NEAR(m.se, 0.2 / std::sqrt(3.0), 1e-12);  // sample sd 0.2
  const experiment::MeanSe one = experiment::mean_and_se({0.4});
  EXPECT_NEAR(one.mean, 0.4, 1e-12);
  EXPECT_EQ(one.se, 0.0);
  EXPECT_EQ(experiment::mean_and_se({}).n, 0);
}

// Writes a finished run's summary with evaluations (step, rate).
void write_summary(const std::string& dir, int steps, const std::vector<std::pair<int, double>>& evals) {
  fs::create_directories(dir);
  nlohmann::json e = nlohmann::json::array();
  for (const auto& [s, r] : evals) e.push_back({{"step", s}, {"success_rate", r}});
  data::write_json(dir + "/summary.json",
                   {{"steps", steps}, {"evals", e}, {"train_seconds", 10.0}, {"eval_seconds", 2.0}});
}

TEST(ExperimentResults, AggregatesTheMaximumOverEvaluationsAcrossSeeds) {
  const std::string out = tmp_dir("aggregate");
  const experiment::Grid g =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "methods": ["seil", "cnn_bc"],
                                                      "demos": [1, 10], "seeds": [0, 1], "config": {"steps": 200}})"),
                             "grid.json");
  const std::string base = out + "/runs/block_in_bowl/";
  write_summary(base + "seil/demos1/seed0", 200, {{100, 0.5}, {200, 0.4}});  // best 0.5
  write_summary(base + "seil/demos1/seed1", 200, {{100, 0.6}, {200, 0.7}});  // best 0.7
  write_summary(base + "seil/demos10/seed0", 200, {{100, 0.9}, {200, 1.0}});
  write_summary(base + "seil/demos10/seed1", 200, {{100, 1.0}, {200, 0.9}});
  write_summary(base + "cnn_bc/demos1/seed0", 200, {{100, 0.1}, {200, 0.2}});
  // cnn_bc demos1 seed1: interrupted after one evaluation (metrics only, torn last line).
  fs::create_directories(base + "cnn_bc/demos1/seed1");
  std::ofstream(base + "cnn_bc/demos1/seed1/metrics.jsonl")
      << R"({"step":50,"loss":0.3})"
      << "\n"
      << R"({"eval":{"step":100,"success_rate":0.4,"successes":2,"episodes":5}})"
      << "\n"
      << R"({"step":150,"lo)";
  // cnn_bc demos10: nothing yet.

  // A finished run's own config.json is compared with the grid's settings for it.
  const nlohmann::json carried = {{"ts", {{"holding", true}, {"min_motion", 0.2}}}};
  data::write_json(base + "seil/demos1/seed0/config.json", {{"train", {{"lr", 0.01}, {"buffer", carried}}}});
  EXPECT_EQ(experiment::read_results(g, out)[0].mismatch, "/lr");
  // Written before the head output was a setting: a tanh run, which the cpu protocol no longer is.
  data::write_json(
      base + "seil/demos1/seed0/config.json",
      {{"train", {{"threads", 1}, {"steps", 200}, {"buffer", carried}, {"policy", {{"field_norm", true}}}}}});
  EXPECT_EQ(experiment::read_results(g, out)[0].mismatch, "/policy/output");
  // Written before the field norms: a run of the network without them, which SEIL no longer is.
  data::write_json(
      base + "seil/demos1/seed0/config.json",
      {{"train", {{"threads", 1}, {"steps", 200}, {"buffer", carried}, {"policy", {{"output", "linear"}}}}}});
  EXPECT_EQ(experiment::read_results(g, out)[0].mismatch, "/policy/field_norm");
  // Written before held objects were carried: a run without those samples.
  const nlohmann::json policy = {{"output", "linear"}, {"field_norm", true}};
  data::write_json(base + "seil/demos1/seed0/config.json",
                   {{"train", {{"threads", 1}, {"steps", 200}, {"policy", policy}}}});
  EXPECT_EQ(experiment::read_results(g, out)[0].mismatch, "/buffer/ts/holding");
  // Written before the expert's pauses were left alone: a run that simulated them.
  data::write_json(
      base + "seil/demos1/seed0/config.json",
      {{"train", {{"threads", 1}, {"steps", 200}, {"policy", policy}, {"buffer", {{"ts", {{"holding", true}}}}}}}});
  EXPECT_EQ(experiment::read_results(g, out)[0].mismatch, "/buffer/ts/min_motion");
  data::write_json(base + "seil/demos1/seed0/config.json",
                   {{"train", {{"threads", 1}, {"steps", 200}, {"buffer", carried}, {"policy", policy}}}});

  // A run without Transition Simulation is the same run whatever its TS settings say.
  data::write_json(base + "cnn_bc/demos1/seed0/config.json",
                   {{"train", {{"threads", 1}, {"steps", 200}, {"policy", {{"output", "linear"}}}}}});

  const std::vector<experiment::RunResult> results = experiment::read_results(g, out);
  ASSERT_EQ(results.size(), 8u);
  for (const experiment::RunResult& r : results) EXPECT_EQ(r.mismatch, "");
  EXPECT_EQ(results[0].status, experiment::RunStatus::kDone);
  EXPECT_DOUBLE_EQ(results[0].best_success_rate(), 0.5);
  EXPECT_EQ(results[5].status, experiment::RunStatus::kPartial);
  EXPECT_EQ(results[5].steps_done, 100);
  EXPECT_EQ(results[6].status, experiment::RunStatus::kPending);

  const std::vector<experiment::CellSummary> cells = experiment::summarise(results);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_NEAR(cells[0].best.mean, 0.6, 1e-12);
  EXPECT_NEAR(cells[0].best.se, 0.1, 1e-12);
  EXPECT_NEAR(cells[1].best.mean, 1.0, 1e-12);
  EXPECT_NEAR(cells[1].best.se, 0.0, 1e-12);
  EXPECT_NEAR(cells[2].best.mean, 0.3, 1e-12);
  EXPECT_EQ(cells[2].finished, 1);
  EXPECT_EQ(cells[3].best.n, 0);

  EXPECT_EQ(experiment::results_table_markdown(g, cells),
            "| method | block_in_bowl 1 | block_in_bowl 10 |\n"
            "|---|---:|---:|\n"
            "| seil | 60.0 ± 10.0 | 100.0 ± 0.0 |\n"
            "| cnn_bc | 30.0 ± 10.0 (1/2 done) | pending |\n");
  // The paper's figures for the same cells, same layout (Table I: SEIL 75.0 / 100, CNN BC
  // 19.0 / 99.0 on Block in Bowl at 1 / 10 demonstrations).
  EXPECT_EQ(experiment::paper_table_markdown(g, cells),
            "| method | block_in_bowl 1 | block_in_bowl 10 |\n"
            "|---|---:|---:|\n"
            "| seil | 75.0 | 100.0 |\n"
            "| cnn_bc | 19.0 | 99.0 |\n");
  // A variant with settings of its own has no paper figure; one renamed keeps its method's,
  // and a cell the paper did not run reads "-".
  const experiment::Grid ablation =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["shoe_packing"], "demos": [5, 20],
      "variants": [{"name": "seil_without_ts", "method": "equi_bc"},
                   {"name": "seil_fp32", "method": "seil", "config": {"precision": "fp32"}}]})"),
                             "ablation.json");
  EXPECT_EQ(experiment::paper_table_markdown(ablation, experiment::summarise(experiment::read_results(ablation, out))),
            "| method | shoe_packing 5 | shoe_packing 20 |\n"
            "|---|---:|---:|\n"
            "| seil_without_ts (Equi BC) | 22.5 | - |\n");

  const std::string csv = experiment::results_csv(results);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "task,variant,method,demos,seed,status,steps_done,steps,best_success_rate,best_step,last_success_rate,"
            "evaluations,train_seconds,eval_seconds");
  EXPECT_NE(csv.find("\nblock_in_bowl,seil,seil,1,0,done,200,200,0.500000,100,0.400000,2,10.0,2.0\n"),
            std::string::npos);
  EXPECT_NE(csv.find("\nblock_in_bowl,cnn_bc,cnn_bc,10,1,pending,0,200,,-1,,0,0.0,0.0"), std::string::npos);

  // Convergence: the mean over seeds at each step all of a cell's runs have reached.
  const std::vector<experiment::Curve> curves = experiment::convergence_curves(results);
  ASSERT_EQ(curves.size(), 4u);
  ASSERT_EQ(curves[0].points.size(), 2u);
  EXPECT_EQ(curves[0].points[1].step, 200);
  EXPECT_NEAR(curves[0].points[1].success_rate, 0.55, 1e-12);
  ASSERT_EQ(curves[2].points.size(), 1u);  // the partial run has only reached step 100
  EXPECT_NEAR(curves[2].points[0].success_rate, 0.25, 1e-12);
  EXPECT_TRUE(curves[3].points.empty());
}

TEST(ExperimentResults, ARunIsReusableOnlyWithTheSameTaskDemonstrationsSettingsAndSteps) {
  const experiment::Grid source = experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"],
      "variants": [{"name": "seil_without_ts", "method": "equi_bc"}, {"name": "seil", "method": "seil"}],
      "demos": [1, 5], "seeds": [0], "config": {"steps": 200}})"),
                                                         "source.json");
  ASSERT_EQ(source.runs.size(), 4u);  // equi_bc 1, equi_bc 5, seil 1, seil 5
  std::vector<experiment::RunResult> done(source.runs.size());
  for (experiment::RunResult& r : done) {
    r.status = experiment::RunStatus::kDone;
    r.demo_seeds = {11, 12, 13, 14, 15};
  }
  done[0].demo_seeds = {11};
  done[2].demo_seeds = {11};
  // Another name for the same method and settings: found, whatever the variant is called.
  const experiment::Grid same =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "methods": ["equi_bc"],
      "demos": [5], "seeds": [0], "config": {"steps": 200}})"),
                             "same.json");
  EXPECT_EQ(experiment::find_reusable_run(same.runs[0], {11, 12, 13, 14, 15}, source, done), 1);
  // Other demonstrations, other steps, other settings, another seed: not the same run.
  EXPECT_EQ(experiment::find_reusable_run(same.runs[0], {11, 12, 13, 14, 16}, source, done), -1);
  const experiment::Grid longer =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "methods": ["equi_bc"],
      "demos": [5], "seeds": [0], "config": {"steps": 300}})"),
                             "longer.json");
  EXPECT_EQ(experiment::find_reusable_run(longer.runs[0], {11, 12, 13, 14, 15}, source, done), -1);
  const experiment::Grid other =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "methods": ["equi_bc"],
      "demos": [5], "seeds": [0], "config": {"steps": 200, "lr": 0.01}})"),
                             "other.json");
  EXPECT_EQ(experiment::find_reusable_run(other.runs[0], {11, 12, 13, 14, 15}, source, done), -1);
  const experiment::Grid seed1 =
      experiment::parse_grid(nlohmann::json::parse(R"({"tasks": ["block_in_bowl"], "methods": ["equi_bc"],
      "demos": [5], "seeds": [1], "config": {"steps": 200}})"),
                             "seed1.json");
  EXPECT_EQ(experiment::find_reusable_run(seed1.runs[0], {11, 12, 13, 14, 15}, source, done), -1);
  // A source run that is unfinished, differs from its own grid, or never recorded its
  // demonstrations is not reused.
  for (auto spoil : {+[](experiment::RunResult& r) { r.status = experiment::RunStatus::kPartial; },
                     +[](experiment::RunResult& r) { r.mismatch = "/lr"; },
                     +[](experiment::RunResult& r) { r.demo_seeds.clear(); }}) {
    std::vector<experiment::RunResult> spoiled = done;
    spoil(spoiled[1]);
    EXPECT_EQ(experiment::find_reusable_run(same.runs[0], {11, 12, 13, 14, 15}, source, spoiled), -1);
  }
}

}  // namespace
}  // namespace seil
