#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>

#include "checkpoint_weights.h"
#include "seil/core/cpu_info.h"
#include "seil/core/error.h"
#include "seil/data/demo_file.h"
#include "seil/eval/evaluator.h"
#include "seil/eval/policy_runner.h"
#include "seil/nn/implicit_policy.h"
#include "seil/nn/sampling.h"
#include "seil/sim/config_json.h"
#include "seil/tasks/episode_workers.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/train/checkpoint.h"
#include "seil/train/trainer.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

std::string tmp_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/train/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Two Block Stacking demonstrations with small cameras, written once.
const std::string& demo_file() {
  static const std::string path = [] {
    // Per process: ctest runs each test of this file in a process of its own, in parallel.
    const std::string dir = tmp_dir("demos_" + std::to_string(::getpid()));
    sim::SimulationConfig sim;
    sim.rig = sim::CameraRigConfig::reference(64);
    tasks::Environment env(tasks::make_task("block_stacking"), sim);
    data::DemoWriter writer(
        dir + "/demos.h5",
        {{"env_name", "block_stacking"}, {"env_kwargs", {{"simulation", sim::simulation_config_json(sim)}}}},
        sim.limits);
    for (int k = 0; k < 2; ++k) writer.add(tasks::expert_episode(env, derive_seed(3, k)));
    writer.finish();
    return dir + "/demos.h5";
  }();
  return path;
}

train::TrainConfig tiny(const std::string& method) {
  train::TrainConfig c = train::make_train_config(method, "cpu");
  c.steps = 6;
  c.batch_size = 4;
  c.eval_every = 3;
  c.eval_episodes = 0;
  c.log_every = 3;
  c.threads = 1;
  // The smallest the equivariant layout takes: 64 x 64 without the first pool.
  c.policy.input_size = method == "seil" || method == "equi_bc" ? 64 : 32;
  c.policy.first_pool = false;
  c.policy.n_hidden = 8;
  c.policy.ibc_negatives = 16;
  c.policy.ibc_samples = 32;
  c.buffer.observation.size_px = c.policy.input_size;
  c.buffer.rotation.angles_per_sample = 4;
  return c;
}

nlohmann::json run(const train::TrainConfig& c, const std::string& out) {
  train::TrainRequest r;
  r.config = c;
  r.data = demo_file();
  r.out = out;
  return train::train(r);
}

using test::flat_weights;

TEST(TrainConfig, JsonRoundTripAndBadFields) {
  train::TrainConfig c = train::make_train_config("cnn_bc_ts", "paper");
  c.buffer.rotation.out_of_box = augment::OutOfBoxRule::kClip;
  c.seed = 17;
  const train::TrainConfig back = train::train_config_from_json(to_json(c), train::TrainConfig{}, "test");
  EXPECT_EQ(to_json(back), to_json(c));
  EXPECT_EQ(back.policy.architecture, nn::Architecture::kCnn);
  EXPECT_TRUE(back.buffer.transition_simulation);
  EXPECT_EQ(back.buffer.rotation.out_of_box, augment::OutOfBoxRule::kClip);
  EXPECT_THROW(train::train_config_from_json({{"stpes", 5}}, c, "f.json"), Error);
  EXPECT_THROW(train::train_config_from_json({{"steps", "many"}}, c, "f.json"), Error);
  EXPECT_THROW(train::make_train_config("dqn", "cpu"), Error);
  EXPECT_THROW(train::make_train_config("seil", "gpu"), Error);
  try {
    train::make_train_config("dqn", "gpu");
    ADD_FAILURE() << "no error for an unknown method and protocol";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown method 'dqn' (known: seil, equi_bc, cnn_bc, cnn_bc_ts, implicit_bc)");
  }
  EXPECT_EQ(name_list(train::protocol_names(), " or "), "cpu or paper");
  EXPECT_EQ(name_list({"a"}, " or "), "a");
  EXPECT_EQ(name_list({}), "");
  try {
    train::train_config_from_json({{"policy", {{"n_hiden", 3}}}}, c, "f.json");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("policy/n_hiden"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(train::make_train_config("equi_bc", "cpu").buffer.transition_simulation);
  EXPECT_EQ(train::make_train_config("implicit_bc", "cpu").weight_decay, 0.0);
  try {
    train::train_config_from_json({{"policy", {{"output", "sigmoid"}}}}, c, "f.json");
    ADD_FAILURE() << "no error for an unknown output";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.json: field 'policy/output'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sigmoid"), std::string::npos) << e.what();
  }
}

TEST(TrainConfig, EveryValueOutOfItsRangeIsAnErrorNamingTheFileFieldAndValue) {
  const train::TrainConfig base = train::make_train_config("seil", "cpu");
  auto error_of = [&base](const nlohmann::json& j) {
    try {
      train::train_config_from_json(j, base, "f.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of({{"threads", 0}}), "f.json: field 'threads': must be from 1 to 1024, got 0");
  EXPECT_EQ(error_of({{"batch_size", -2}}), "f.json: field 'batch_size': must be from 1 to 65536, got -2");
  EXPECT_EQ(error_of({{"steps", 0}}), "f.json: field 'steps': must be at least 1, got 0");
  EXPECT_EQ(error_of({{"eval_episodes", -1}}), "f.json: field 'eval_episodes': must be at least 0, got -1");
  EXPECT_NE(error_of({{"lr", 0.0}}).find("f.json: field 'lr': must be a positive number"), std::string::npos);
  EXPECT_EQ(error_of({{"device", "foo"}}), "f.json: field 'device': unknown device 'foo' (known: cpu, cuda, cuda:N)");
  EXPECT_EQ(error_of({{"method", "dqn"}}).substr(0, 22), "f.json: field 'method'");
  EXPECT_EQ(error_of({{"buffer", {{"rotation", {{"angles_per_sample", 0}}}}}}),
            "f.json: field 'buffer/rotation/angles_per_sample': must be from 1 to 1024, got 0");
  // Sizes that would exhaust memory long before training: bounded, not a bad_alloc.
  EXPECT_EQ(error_of({{"buffer", {{"observation", {{"size_px", 100000}}}}}}),
            "f.json: field 'buffer/observation/size_px': must be from 8 to 1024, got 100000");
  EXPECT_EQ(error_of({{"policy", {{"ibc_iterations", 5000}}}}),
            "f.json: field 'policy/ibc_iterations': must be from 1 to 1000, got 5000");
  // Shapes the policy's layout cannot take, named before any network is built.
  EXPECT_NE(error_of({{"policy", {{"n_hidden", 12}}}}).find("n_hidden must be a positive multiple of 8"),
            std::string::npos);
  EXPECT_NE(error_of({{"policy", {{"input_size", 32}}}, {"buffer", {{"observation", {{"size_px", 32}}}}}})
                .find("EquivariantPolicy: input_size 32 with first_pool=false"),
            std::string::npos);
  EXPECT_EQ(error_of({{"policy", {{"input_size", 128}, {"first_pool", true}}}}),
            "f.json: field 'policy/input_size': the equivariant network takes the observation's size "
            "(buffer/observation/size_px 64), got 128");
  EXPECT_NE(error_of({{"policy", {{"architecture", "mlp"}}}}).find("field 'policy/architecture'"), std::string::npos);
  EXPECT_NO_THROW(
      train::train_config_from_json({{"policy", {{"n_hidden", 4}}}}, train::make_train_config("cnn_bc", "cpu"), "f"));
  // In range: accepted, a CUDA device too (a saved config may name one this machine lacks).
  EXPECT_EQ(error_of({{"threads", 1}, {"eval_episodes", 0}, {"device", "cuda:1"}}), "no error");
  EXPECT_NO_THROW(train::check_train_config(train::make_train_config("implicit_bc", "paper"), "paper"));
}

TEST(TrainConfig, TheCpuProtocolRegressesTheRawOutputAndThePaperProtocolKeepsTheReferenceTanh) {
  for (const std::string& method : train::method_names()) {
    if (method == "implicit_bc") continue;  // an energy model: no head output to choose
    EXPECT_EQ(train::make_train_config(method, "cpu").policy.output, nn::HeadOutput::kLinear) << method;
    EXPECT_EQ(train::make_train_config(method, "paper").policy.output, nn::HeadOutput::kTanh) << method;
  }
}

TEST(TrainConfig, ASavedConfigWithoutTheOutputFieldWasATanhRun) {
  const train::TrainConfig linear = train::make_train_config("seil", "cpu");
  ASSERT_EQ(linear.policy.output, nn::HeadOutput::kLinear);
  nlohmann::json old = to_json(linear);
  old["policy"].erase("output");  // as every config.json written before the field existed
  EXPECT_EQ(train::saved_train_config_from_json(old, linear, "config.json").policy.output, nn::HeadOutput::kTanh);
  EXPECT_EQ(train::train_config_from_json(old, linear, "override.json").policy.output,
            nn::HeadOutput::kLinear);  // an override keeps the base
  EXPECT_EQ(train::saved_train_config_from_json(to_json(linear), train::TrainConfig{}, "config.json").policy.output,
            nn::HeadOutput::kLinear);
}

TEST(TrainConfig, ASavedConfigWithoutTheWarmUpFieldHadNone) {
  train::TrainConfig warm = train::make_train_config("seil", "cpu");
  warm.lr_warmup = 100;
  nlohmann::json old = to_json(warm);
  old.erase("lr_warmup");
  EXPECT_EQ(train::saved_train_config_from_json(old, warm, "config.json").lr_warmup, 0);
  EXPECT_EQ(train::saved_train_config_from_json(to_json(warm), train::TrainConfig{}, "config.json").lr_warmup, 100);
  try {
    train::train_config_from_json({{"lr_warmup", -5}}, warm, "f.json");
    ADD_FAILURE() << "no error for a negative warm-up";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.json: field 'lr_warmup'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-5"), std::string::npos) << e.what();
  }
}

// Found by fuzz/train_config_fuzz: filling in a field added since a saved config was written
// indexed into whatever stood at its parent, and a number there escaped as nlohmann's
// out_of_range instead of an error naming the field.
TEST(TrainConfig, ASavedConfigWithANumberWhereAGroupBelongsNamesTheField) {
  const train::TrainConfig base = train::make_train_config("seil", "cpu");
  for (const std::string group : {"buffer", "policy"}) {
    nlohmann::json saved = to_json(base);
    saved[group] = 1e-05;
    try {
      train::saved_train_config_from_json(saved, base, "config.json");
      ADD_FAILURE() << "no error for a number as " << group;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), "config.json: field '" + group + "': expected an object of settings, got 1e-05");
    }
  }
  nlohmann::json ts_text = to_json(base);
  ts_text["buffer"]["ts"] = "x";
  EXPECT_THROW(train::saved_train_config_from_json(ts_text, base, "config.json"), Error);
  // A key that spells a setting's path is not that setting.
  try {
    train::train_config_from_json({{"buffer/ts/sigma", 0.5}}, base, "f.json");
    ADD_FAILURE() << "a key holding slashes was taken";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "f.json: field 'buffer~1ts~1sigma' is not a training setting");
  }
  EXPECT_THROW(
      {
        try {
          train::train_config_from_json({{std::string(100000, 'q'), 1}}, base, "f.json");
        } catch (const Error& e) {
          EXPECT_EQ(std::string(e.what()), "f.json: field '" + std::string(80, 'q') +
                                               "... (100000 characters in all)' is not a training setting");
          throw;
        }
      },
      Error);
  // A value that is no integer, or too large for its type, is told the setting's own range.
  const auto message_of = [&](const nlohmann::json& j) {
    try {
      train::train_config_from_json(j, base, "f.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message_of({{"batch_size", "x"}}),
            "f.json: field 'batch_size': expected an integer from 1 to 65536, got \"x\"");
  EXPECT_EQ(message_of({{"steps", 3000000000LL}}),
            "f.json: field 'steps': expected an integer from 1 to 2147483647, got 3000000000");
  EXPECT_EQ(message_of({{"steps", 1e20}}),
            "f.json: field 'steps': expected an integer from 1 to 2147483647, got 1e+20");
}

TEST(TrainConfig, LearningRateWarmsUpLinearlyThenDecaysStepwise) {
  train::TrainConfig c;
  c.lr = 1e-3;
  EXPECT_EQ(train::learning_rate_at(c, 0), 1e-3);  // no schedule: constant
  EXPECT_EQ(train::learning_rate_at(c, 5000), 1e-3);
  c.lr_warmup = 4;
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 0), 0.25e-3);  // the first update already moves
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 1), 0.5e-3);
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 3), 1e-3);
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 4), 1e-3);
  c.lr_step_every = 2;
  c.lr_gamma = 0.5;
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 1), 0.5e-3 * 1.0);
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 2), 0.75e-3 * 0.5);
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 5), 1e-3 * 0.25);
  c.lr_warmup = 0;
  EXPECT_DOUBLE_EQ(train::learning_rate_at(c, 4), 1e-3 * 0.25);  // StepLR as before the warm-up existed
}

TEST(Trainer, InterruptedAndResumedRunEndsWithTheSameWeights) {
  const std::string whole = tmp_dir("whole"), parts = tmp_dir("parts");
  for (const std::string method : {"cnn_bc", "implicit_bc"}) {
    fs::remove_all(whole), fs::remove_all(parts);
    const train::TrainConfig c = tiny(method);
    run(c, whole);
    train::TrainConfig first = c;
    first.steps = 3;
    run(first, parts);
    const nlohmann::json summary = run(c, parts);  // resumes at step 3 from parts/last.ckpt
    EXPECT_EQ(summary["steps"], 6);
    EXPECT_TRUE(torch::equal(flat_weights(whole + "/last.ckpt"), flat_weights(parts + "/last.ckpt"))) << method;
    // The checkpoint and the summary name the demonstrations, as the file's header does.
    const std::vector<std::uint64_t> seeds = data::read_demo_header(demo_file()).seeds;
    EXPECT_EQ(train::load_checkpoint(parts + "/last.ckpt", torch::kCPU).meta.demo_seeds, seeds);
    EXPECT_EQ(summary["demo_seeds"].get<std::vector<std::uint64_t>>(), seeds);
  }
}

TEST(Trainer, TheWarmUpChangesTheUpdatesAndResumesWhereItStopped) {
  const std::string cold = tmp_dir("cold"), whole = tmp_dir("warm_whole"), parts = tmp_dir("warm_parts");
  train::TrainConfig c = tiny("cnn_bc");
  run(c, cold);
  c.lr_warmup = 5;  // the interruption at step 3 falls inside it
  run(c, whole);
  train::TrainConfig first = c;
  first.steps = 3;
  run(first, parts);
  run(c, parts);
  const torch::Tensor w = flat_weights(whole + "/last.ckpt");
  EXPECT_TRUE(torch::equal(w, flat_weights(parts + "/last.ckpt")));
  EXPECT_FALSE(torch::equal(w, flat_weights(cold + "/last.ckpt")));
}

TEST(Trainer, DiagnosticsAreWrittenAndLeaveTheWeightsBitIdentical) {
  const std::string plain = tmp_dir("diag_plain"), diagnosed = tmp_dir("diag_on");
  const train::TrainConfig c = tiny("seil");
  run(c, plain);
  train::TrainRequest r;
  r.config = c;
  r.data = demo_file();
  r.out = diagnosed;
  r.diagnose_every = 2;
  train::train(r);
  EXPECT_TRUE(torch::equal(flat_weights(plain + "/last.ckpt"), flat_weights(diagnosed + "/last.ckpt")));
  EXPECT_FALSE(fs::exists(plain + "/diagnostics.jsonl"));
  std::ifstream in(diagnosed + "/diagnostics.jsonl");
  std::vector<int> steps;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    steps.push_back(j["step"].get<int>());
    EXPECT_EQ(j["stages"].size(), 7u);
    const double share = j["features"]["orientation_share"].get<double>();
    EXPECT_GE(share, j["features"]["standard_share"].get<double>());
    EXPECT_LE(share, 1.0);
    EXPECT_GT(j["head_grad"]["p_open"].get<double>(), 0.0);
    for (const char* dim : {"p_open", "dx", "dy", "dz", "dyaw"}) EXPECT_GE(j["loss"][dim].get<double>(), 0.0);
  }
  EXPECT_EQ(steps, (std::vector<int>{1, 2, 4, 6}));
}

// tests/data/seil_before_field_norm.ckpt is tiny("seil")'s last checkpoint as the code before
// the field norms and the carried held objects trained it (the plain run of the test above, on a
// processor with AVX-512 BF16 and no AMX). The switches that turn them off must give back that
// network exactly: its checkpoint loads as a run without them, and the same run retrained ends
// on the same bits.
TEST(Trainer, TheFieldNormAndHoldingSwitchesRestoreTheNetworkOfTheCodeBeforeThem) {
  const std::string before = std::string(SEIL_TEST_DATA) + "/seil_before_field_norm.ckpt";
  const train::LoadedCheckpoint old = train::load_checkpoint(before, torch::kCPU);
  EXPECT_FALSE(old.meta.config.policy.field_norm);
  EXPECT_EQ(old.meta.step, 6);
  EXPECT_TRUE(train::make_train_config("seil", "cpu").policy.field_norm);
  EXPECT_TRUE(train::make_train_config("equi_bc", "paper").policy.field_norm);
  EXPECT_FALSE(train::make_train_config("cnn_bc", "cpu").policy.field_norm);
  EXPECT_TRUE(train::make_train_config("seil", "cpu").buffer.ts.holding);
  EXPECT_FALSE(old.meta.config.buffer.ts.holding);
  train::TrainConfig c = tiny("seil");
  c.policy.field_norm = false;
  c.buffer.ts.holding = false;
  c.buffer.ts.min_motion = 0.0;
  EXPECT_EQ(train::config_mismatch(old.meta.config, c), "");  // a grid reuses such a run as it is
  const std::string out = tmp_dir("switch_off");
  run(c, out);
  // The demonstrations carry a cube: with the carried samples on, the same run ends elsewhere.
  c.buffer.ts.holding = true;
  const std::string carried = tmp_dir("switch_holding_on");
  run(c, carried);
  EXPECT_FALSE(torch::equal(flat_weights(carried + "/last.ckpt"), flat_weights(out + "/last.ckpt")));
  const CpuInfo cpu = read_cpu_info();
  const auto has = [&cpu](const char* e) {
    return std::find(cpu.extensions.begin(), cpu.extensions.end(), e) != cpu.extensions.end();
  };
  if (!has("avx512_bf16") || has("amx_bf16")) {
    GTEST_SKIP() << "bf16 kernels differ from those the checkpoint was trained with on " << describe(cpu);
  }
  EXPECT_TRUE(torch::equal(flat_weights(out + "/last.ckpt"), flat_weights(before)));
}

// Recomputed statistics change what eval mode sees, never the weights; a run saved before
// the setting reads as one without it.
TEST(Trainer, RecomputedNormStatisticsLeaveTheWeightsAndReplaceTheRunningStatistics) {
  const std::string plain = tmp_dir("stats_plain"), recomputed = tmp_dir("stats_recomputed");
  train::TrainConfig c = tiny("seil");
  ASSERT_TRUE(c.policy.field_norm);
  run(c, plain);
  c.norm_statistics_batches = 3;
  run(c, recomputed);
  EXPECT_TRUE(torch::equal(flat_weights(plain + "/last.ckpt"), flat_weights(recomputed + "/last.ckpt")));
  const auto buffers = [](const std::string& checkpoint) {
    std::vector<torch::Tensor> all;
    for (const auto& b : train::load_checkpoint(checkpoint, torch::kCPU).policy->buffers()) {
      if (b.is_floating_point()) all.push_back(b.detach().flatten().to(torch::kFloat64));
    }
    return torch::cat(all);
  };
  EXPECT_FALSE(torch::equal(buffers(plain + "/last.ckpt"), buffers(recomputed + "/last.ckpt")));
  EXPECT_EQ(train::config_mismatch(train::load_checkpoint(plain + "/last.ckpt", torch::kCPU).meta.config, c),
            "/norm_statistics_batches");
  const train::LoadedCheckpoint old =
      train::load_checkpoint(std::string(SEIL_TEST_DATA) + "/seil_before_field_norm.ckpt", torch::kCPU);
  EXPECT_EQ(old.meta.config.norm_statistics_batches, 0);
}

TEST(Trainer, AResumeWithAnotherConfigIsRefused) {
  const std::string out = tmp_dir("mismatch");
  run(tiny("cnn_bc"), out);
  train::TrainConfig other = tiny("cnn_bc");
  other.lr = 0.5;
  try {
    run(other, out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lr"), std::string::npos) << e.what();
  }
}

TEST(Trainer, EvaluatesWritesCheckpointsAndSummary) {
  const std::string out = tmp_dir("eval");
  train::TrainConfig c = tiny("seil");
  c.eval_episodes = 1;
  const nlohmann::json s = run(c, out);
  EXPECT_EQ(s["evals"].size(), 2u);  // at steps 3 and 6
  EXPECT_EQ(s["method"], "seil");
  EXPECT_GE(s["best_success_rate"].get<double>(), 0.0);
  EXPECT_GT(s["buffer"]["simulated"].get<int>(), 0);
  // This test process holds at least the buffer and the network (VmHWM, megabytes).
  EXPECT_GT(s["peak_rss_mb"].get<double>(), s["buffer"]["bytes"].get<double>() / (1 << 20));
  for (const char* f : {"best.ckpt", "last.ckpt", "config.json", "summary.json", "metrics.jsonl"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  // The checkpoint is self-contained: config, limits, group, task, simulation.
  const train::LoadedCheckpoint loaded = train::load_checkpoint(out + "/last.ckpt", torch::kCPU);
  EXPECT_EQ(loaded.meta.task, "block_stacking");
  EXPECT_EQ(loaded.meta.config.policy.architecture, nn::Architecture::kEquivariant);
  EXPECT_EQ(loaded.meta.step, 6);
  EXPECT_EQ(loaded.meta.simulation["cameras"][0]["resolution"], 64);
}

TEST(Checkpoint, RoundTripGivesIdenticalOutputsAndBadFilesAreClearErrors) {
  const std::string dir = tmp_dir("checkpoint");
  train::TrainConfig c = tiny("cnn_bc");
  torch::manual_seed(1);
  auto policy = nn::make_policy(c.policy);
  train::CheckpointMeta meta;
  meta.config = c;
  meta.task = "block_stacking";
  train::save_checkpoint(dir + "/a.ckpt", meta, *policy, nullptr);
  const train::LoadedCheckpoint back = train::load_checkpoint(dir + "/a.ckpt", torch::kCPU);
  const torch::Tensor x = torch::rand({3, 2, 32, 32});
  EXPECT_TRUE(torch::equal(policy->act(x), back.policy->act(x)));
  EXPECT_FALSE(fs::exists(dir + "/a.ckpt.partial"));

  EXPECT_THROW(train::load_checkpoint(dir + "/missing.ckpt", torch::kCPU), Error);
  std::ofstream(dir + "/text.ckpt") << "not a checkpoint";
  EXPECT_THROW(train::load_checkpoint(dir + "/text.ckpt", torch::kCPU), Error);
  std::ifstream in(dir + "/a.ckpt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir + "/cut.ckpt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    train::load_checkpoint(dir + "/cut.ckpt", torch::kCPU);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.ckpt"), std::string::npos);
  }
  // Weights of another shape than the config says.
  train::TrainConfig wider = c;
  wider.policy.n_hidden = 16;
  auto other = nn::make_policy(wider.policy);
  train::save_checkpoint(dir + "/mismatch.ckpt", meta, *other, nullptr);
  EXPECT_THROW(train::load_checkpoint(dir + "/mismatch.ckpt", torch::kCPU), Error);
}

// Found by fuzz/checkpoint_fuzz: one byte of the archive's TorchScript code changed makes
// libtorch's loader throw its compiler's torch::jit::ErrorReport, which is no c10::Error.
TEST(Checkpoint, DamagedTorchScriptCodeIsAnErrorNamingTheFile) {
  const std::string path = SEIL_FUZZ_CORPUS "/checkpoint/damaged_torchscript.ckpt";
  std::string message;
  try {
    train::load_checkpoint(path, torch::kCPU);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_EQ(message.substr(0, message.find(" (")), path + ": not a seil checkpoint, or damaged");
}

TEST(ImplicitPolicy, DerivativeFreeOptimiserFindsTheMinimumOfAKnownEnergy) {
  torch::manual_seed(2);
  nn::PolicyConfig c;
  const torch::Tensor target = torch::tensor({{0.3f, -0.6f, 0.1f, 0.8f, -0.2f}, {-0.9f, 0.5f, 0.0f, -0.4f, 0.7f}});
  // A sharp bowl (a trained energy model's minima are sharp: softmax(-E) at temperature 1
  // only focuses the population when energies differ by many units).
  auto energy = [&target](const torch::Tensor& a) { return 200 * (a - target.unsqueeze(1)).pow(2).sum(-1); };
  // The reference's settings (2048 samples, 3 iterations) land within the last noise scale
  // (0.08); more iterations refine further. A uniform guess is off by about 1.
  const torch::Tensor best = nn::ImplicitPolicyImpl::optimise(energy, 2, c, torch::TensorOptions());
  EXPECT_LT((best - target).abs().max().item<float>(), 0.15f);
  c.ibc_iterations = 8;
  const torch::Tensor finer = nn::ImplicitPolicyImpl::optimise(energy, 2, c, torch::TensorOptions());
  EXPECT_LT((finer - target).abs().max().item<float>(), 0.03f);
}

// The implicit policy samples its actions: with each episode's sampler seeded from the
// episode, two workers give exactly the episodes of one worker, and a rerun repeats them.
TEST(Evaluator, TwoWorkersGiveTheSameEpisodesAsOne) {
  torch::set_num_threads(2);
  torch::manual_seed(5);
  nn::PolicyConfig c;
  c.architecture = nn::Architecture::kImplicit;
  c.input_size = 32;
  c.n_hidden = 8;
  c.ibc_samples = 64;
  auto policy = nn::make_policy(c);
  policy->eval();
  obs::ObservationConfig observation;
  observation.size_px = 32;
  sim::SimulationConfig sim;
  sim.rig = sim::CameraRigConfig::reference(64);
  const eval::PolicyRunner runner(policy, observation, FusionOptions{}, sim.limits, torch::kCPU);
  tasks::Environment env(tasks::make_task("block_stacking"), sim);
  eval::EvalOptions options;
  options.episodes = 4;
  options.seed = 77;
  options.on_episode_start = [&runner](std::uint64_t seed) { runner.begin_episode(seed); };
  const tasks::PolicyFn act = [&runner](const Observation& o) { return runner(o); };
  auto evaluate_with = [&](int workers) {
    const tasks::EnvironmentPool pool(env, workers);
    std::vector<std::vector<double>> actions(options.episodes);
    eval::EvalOptions o = options;
    o.on_episode = [&](int index, const Episode& e) {
      for (const Action& a : e.actions) actions[index].push_back(a.dx + 10 * a.dy + 100 * a.dz + 1000 * a.dyaw);
    };
    const eval::EvalResult r = eval::evaluate(pool.envs(), act, o);
    return std::make_pair(r, actions);
  };
  const auto [one, one_actions] = evaluate_with(1);
  const auto [two, two_actions] = evaluate_with(2);
  const auto [again, again_actions] = evaluate_with(2);
  EXPECT_EQ(one.seeds, two.seeds);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.success, two.success);
  EXPECT_EQ(one_actions, two_actions);
  EXPECT_EQ(two_actions, again_actions);
  ASSERT_FALSE(one_actions[0].empty());
  nn::clear_sampling_seed();
}

// The gradients reach every layer: both policies bring the loss on eight real steps far
// below its start. The best loss of the run is checked, not the last: the equivariant
// network at Adam 1e-3 often collapses on so small a batch (its invariant outputs, p and
// dz, saturate the tanh for every sample at once and stop learning; docs/results.md), and
// whether it does within 300 steps differs between processors.
// A fixed batch of 8 real steps, fitted by Adam at the protocols' lr 1e-3 for 300 steps;
// returns {first loss, best loss, last loss}.
std::array<double, 3> fit_real_steps(nn::Architecture arch, nn::HeadOutput output) {
  const std::vector<Episode> demos = {data::read_demo(demo_file(), 0)};
  data::BufferConfig b;
  b.observation.size_px = 64;  // the smallest input the equivariant layout takes
  b.transition_simulation = false;
  b.rotation.enabled = false;
  const data::TrainingBuffer buffer(demos, b, ActionLimits{});
  Rng rng(1);
  data::Batch batch = buffer.batch(8, rng);
  const torch::Tensor x = torch::from_blob(batch.images.data(), {8, 2, 64, 64}).clone();
  const torch::Tensor y = torch::from_blob(batch.actions.data(), {8, 5}).clone();
  torch::manual_seed(3);
  nn::PolicyConfig c;
  c.architecture = arch;
  c.input_size = 64;
  c.first_pool = false;
  c.n_hidden = 16;
  c.output = output;
  auto policy = nn::make_policy(c);
  torch::optim::Adam adam(policy->parameters(), torch::optim::AdamOptions(1e-3));
  const double first = policy->loss(x, y).item<double>();
  double best = first, last = first;
  for (int i = 0; i < 300; ++i) {
    adam.zero_grad();
    const torch::Tensor loss = policy->loss(x, y);
    loss.backward();
    adam.step();
    last = loss.item<double>();
    best = std::min(best, last);
  }
  return {first, best, last};
}

TEST(Policies, TinyPoliciesFitAHandfulOfRealSteps) {
  // With the reference's tanh head only the best loss is checked: at lr 1e-3 the equivariant
  // net fits and then collapses on some processors (the invariant outputs saturate the tanh on
  // the wrong side for every sample and MSE through the flat tanh has no gradient left).
  for (const nn::Architecture arch : {nn::Architecture::kCnn, nn::Architecture::kEquivariant}) {
    const auto [first, best, last] = fit_real_steps(arch, nn::HeadOutput::kTanh);
    EXPECT_LT(best, 0.5 * first) << name_of(arch) << ": loss " << first << ", best " << best;
  }
}

TEST(Policies, ALinearHeadFitsAHandfulOfRealStepsAndStaysFitted) {
  // The linear head's MSE keeps a gradient wherever the output is: no collapse, so the last
  // loss must be low too.
  for (const nn::Architecture arch : {nn::Architecture::kCnn, nn::Architecture::kEquivariant}) {
    const auto [first, best, last] = fit_real_steps(arch, nn::HeadOutput::kLinear);
    EXPECT_LT(best, 0.5 * first) << name_of(arch) << ": loss " << first << ", best " << best;
    EXPECT_LT(last, 0.5 * first) << name_of(arch) << ": loss " << first << ", last " << last;
  }
}

TEST(Policies, ALinearHeadActsWithinTheActionBoxAndRegressesTheRawOutput) {
  const torch::Tensor z = torch::tensor({{-3.0, -0.5, 0.0, 0.5, 3.0}});
  const torch::Tensor y = torch::tensor({{-1.0, -1.0, 0.0, 1.0, 1.0}});
  EXPECT_TRUE(
      torch::equal(nn::action_from_head(z, nn::HeadOutput::kLinear), torch::tensor({{-1.0, -0.5, 0.0, 0.5, 1.0}})));
  EXPECT_TRUE(torch::allclose(nn::action_from_head(z, nn::HeadOutput::kTanh), torch::tanh(z)));
  // (4 + 0.25 + 0 + 0.25 + 4) / 5
  EXPECT_NEAR(nn::regression_loss(z, y, nn::HeadOutput::kLinear).item<double>(), 1.7, 1e-6);
  // A wrong-side output z = +3 for a label -1 keeps the gradient 2 (z - y) = 8 through the
  // linear head; through tanh it would be 2 (tanh 3 + 1)(1 - tanh^2 3) = 0.04.
  const torch::Tensor w = torch::tensor({3.0}, torch::requires_grad());
  nn::regression_loss(w, torch::tensor({-1.0}), nn::HeadOutput::kLinear).backward();
  EXPECT_NEAR(w.grad().item<double>(), 8.0, 1e-6);
  EXPECT_THROW(parse_enum<nn::HeadOutput>("relu", "output"), Error);
}

}  // namespace
}  // namespace seil
