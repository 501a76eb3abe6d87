#include "seil/jobs/teleop.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "command_runner.h"
#include "error_of.h"
#include "seil/data/demo_file.h"
#include "seil/jobs/import.h"
#include "seil/tasks/registry.h"
#include "seil/tasks/rollout.h"
#include "seil/teleop/gamepad.h"
#include "seil/teleop/input_event.h"
#include "seil/teleop/recorder.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using teleop::EventKind;
using teleop::InputEvent;
using teleop::kTick_s;

std::string fresh_dir(const std::string& name) {
  const std::string dir = std::string(SEIL_TEST_TMP) + "/teleop/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(TeleopRecorder, TargetStaysWithinOneActionOfTheStepStart) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  teleop::Recorder recorder(env, 3);
  const Pose start = recorder.step_start();
  recorder.apply({0, EventKind::kMoveX, 1.0});
  recorder.apply({0, EventKind::kMoveYaw, -1.0});
  recorder.apply({0, EventKind::kMoveZ, -0.5});
  recorder.advance(0.25);  // half the way at full speed
  EXPECT_NEAR(recorder.target().x - start.x, 0.01, 1e-12);
  EXPECT_NEAR(recorder.target().z - start.z, -0.005, 1e-12);
  recorder.advance(10.0);  // held far longer: stopped at the step space's edge
  const Action a = recorder.pending_action();
  EXPECT_NEAR(a.dx, 0.02, 1e-12);
  EXPECT_NEAR(a.dyaw, -M_PI / 8, 1e-12);
  EXPECT_NEAR(a.dz, -0.02, 1e-12);
  EXPECT_EQ(a.dy, 0.0);
  EXPECT_EQ(a.p_open, 1.0);
}

TEST(TeleopRecorder, RecordStoresTheStepAndTheNextStartsWhereItEnded) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  teleop::Recorder recorder(env, 3);
  recorder.apply({0, EventKind::kMoveY, -1.0});
  recorder.advance(1.0);
  recorder.apply({0, EventKind::kGrasp});
  EXPECT_EQ(recorder.apply({0, EventKind::kRecord}), teleop::RecorderSignal::kRecorded);
  ASSERT_EQ(recorder.episode().num_steps(), 1u);
  EXPECT_EQ(recorder.episode().actions[0].p_open, 0.0);
  EXPECT_NEAR(recorder.episode().actions[0].dy, -0.02, 1e-12);
  EXPECT_EQ(recorder.episode().observations.size(), 2u);
  // The new step starts at the measured pose, the target with it.
  EXPECT_NEAR(recorder.step_start().y, recorder.episode().observations[1].robot.pose.y, 1e-12);
  EXPECT_NEAR(recorder.step_start().y, -0.02, 2e-3);
  EXPECT_EQ(recorder.pending_action().dy, 0.0);
  EXPECT_EQ(recorder.opening_command(), 0.0);  // grasp stays toggled until toggled again
}

TEST(TeleopRecorder, SuccessKeepsAndAbandonDropsAndBothStartTheNextEpisode) {
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  teleop::Recorder recorder(env, 3);
  std::vector<Episode> kept;
  recorder.on_kept = [&kept](const Episode& e) { kept.push_back(e); };
  recorder.apply({0, EventKind::kRecord});
  recorder.apply({0, EventKind::kGrasp});
  EXPECT_EQ(recorder.apply({0, EventKind::kAbandon}), teleop::RecorderSignal::kAbandoned);
  EXPECT_EQ(recorder.episode().num_steps(), 0u);
  EXPECT_EQ(recorder.opening_command(), 1.0);  // the gripper opens between episodes
  recorder.apply({0, EventKind::kRecord});
  recorder.apply({0, EventKind::kRecord});
  EXPECT_EQ(recorder.apply({0, EventKind::kSuccess}), teleop::RecorderSignal::kKept);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].num_steps(), 2u);
  EXPECT_TRUE(kept[0].success);
  EXPECT_EQ(kept[0].seed, derive_seed(3, 1));  // the abandoned episode used seed index 0
  EXPECT_EQ(recorder.kept(), 1);
  EXPECT_EQ(recorder.abandoned(), 1);
  EXPECT_EQ(recorder.apply({0, EventKind::kSave}), teleop::RecorderSignal::kSave);
}

TEST(TeleopInput, FileRoundTripsAndBadLinesNameFileAndLine) {
  const std::string dir = fresh_dir("input");
  {
    teleop::InputLog log(dir + "/in.txt");
    log.write({0.5, EventKind::kMoveX, -0.25});
    log.write({1.0, EventKind::kRecord});
  }
  const auto events = teleop::read_input_file(dir + "/in.txt");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, EventKind::kMoveX);
  EXPECT_EQ(events[0].value, -0.25);
  EXPECT_EQ(events[1].time_s, 1.0);

  auto error_for = [&dir](const std::string& text) {
    write_file(dir + "/bad.txt", text);
    return testing::error_of([&] { teleop::read_input_file(dir + "/bad.txt"); });
  };
  EXPECT_EQ(error_for("0.1 record\n0.2 jump\n"),
            dir +
                "/bad.txt: line 2: unknown event 'jump' (known: move_x, move_y, move_z, move_yaw, record, grasp, "
                "success, abandon, save)");
  EXPECT_EQ(error_for("# comment\n0.1 move_x 2\n"), dir + "/bad.txt: line 2: 'move_x' needs a value in [-1, 1], got 2");
  EXPECT_EQ(error_for("0.1 move_y\n"), dir + "/bad.txt: line 1: 'move_y' needs a value in [-1, 1]");
  EXPECT_EQ(error_for("0.5 record\n0.2 record\n"), dir + "/bad.txt: line 2: time 0.2 is before the previous event's");
  EXPECT_EQ(error_for("soon record\n"), dir + "/bad.txt: line 1: expected a time in seconds, got 'soon'");
  EXPECT_EQ(error_for("0.1 grasp 1\n"), dir + "/bad.txt: line 1: 'grasp' takes no value, got '1'");
}

TEST(TeleopGamepad, ADeviceThatIsNoGamepadIsRefusedByName) {
  EXPECT_EQ(testing::error_of([] { teleop::Gamepad pad("/dev/null"); }),
            "/dev/null: not a gamepad (no sticks or no south button)");
  EXPECT_EQ(testing::error_of([] { teleop::Gamepad pad("/nonexistent/event0"); }),
            "/nonexistent/event0: cannot open the gamepad: No such file or directory");
}

// The input a person would give to do what the task's expert does: per step, each axis held at
// the action's fraction of its limit for half a second (one action's reach at full speed), the
// grasp toggled when the opening changes, then "record"; "success" when the task's check holds.
// Event times sit half a tick before the tick that applies them.
std::vector<InputEvent> expert_input(const std::string& task, std::uint64_t seed, Episode* recorded) {
  tasks::Environment env(tasks::make_task(task));
  teleop::Recorder recorder(env, seed);
  recorder.on_kept = [recorded](const Episode& e) { *recorded = e; };
  std::unique_ptr<tasks::Expert> expert = env.task().make_expert();
  const ActionLimits limits = env.sim().config().limits;
  std::vector<InputEvent> events;
  long tick = 1;
  auto emit = [&](EventKind kind, double value = 0.0) {
    const InputEvent e{(tick - 0.5) * kTick_s, kind, value};
    events.push_back(e);
    recorder.apply(e);
  };
  constexpr int kHoldTicks = 15;
  while (true) {
    const Action a = expert->act(env.sim());
    const double v[4] = {a.dx / limits.dpos_m, a.dy / limits.dpos_m, a.dz / limits.dpos_m, a.dyaw / limits.drot_rad};
    const EventKind axes[4] = {EventKind::kMoveX, EventKind::kMoveY, EventKind::kMoveZ, EventKind::kMoveYaw};
    for (int i = 0; i < 4; ++i) emit(axes[i], v[i]);
    for (int k = 0; k < kHoldTicks; ++k, ++tick) recorder.advance(kTick_s);
    for (int i = 0; i < 4; ++i) emit(axes[i], 0.0);
    if ((a.p_open > 0.5) != (recorder.opening_command() > 0.5)) emit(EventKind::kGrasp);
    emit(EventKind::kRecord);
    recorder.advance(kTick_s), ++tick;
    if (recorder.task_success() || env.steps() >= env.max_steps()) break;
  }
  emit(EventKind::kSuccess);
  recorder.advance(kTick_s), ++tick;
  emit(EventKind::kSave);
  return events;
}

std::string write_input(const std::string& path, const std::vector<InputEvent>& events) {
  teleop::InputLog log(path);
  for (const InputEvent& e : events) log.write(e);
  return path;
}

TEST(TeleopRecorder, ExpertInputRecordsTheExpertsActions) {
  Episode recorded;
  const auto events = expert_input("block_in_bowl", 11, &recorded);
  tasks::Environment env(tasks::make_task("block_in_bowl"));
  const Episode expert = tasks::expert_episode(env, derive_seed(11, 0));
  ASSERT_EQ(recorded.num_steps(), expert.num_steps());
  // Alike to within a micrometre: the target is reached by summing the per-tick moves, and the
  // last bits of a pose carry through the physics.
  for (std::size_t t = 0; t < expert.num_steps(); ++t) {
    EXPECT_NEAR(recorded.actions[t].dx, expert.actions[t].dx, 1e-5) << t;
    EXPECT_NEAR(recorded.actions[t].dyaw, expert.actions[t].dyaw, 1e-5) << t;
    EXPECT_EQ(recorded.actions[t].p_open, expert.actions[t].p_open) << t;
  }
  EXPECT_TRUE(recorded.success);
}

// A virtual X display for the window: Xvfb on a free display number, stopped at the end.
class Xvfb {
 public:
  Xvfb() {
    if (std::system("command -v Xvfb >/dev/null 2>&1") != 0) return;
    for (int n = 90; n < 140; ++n) {
      if (fs::exists("/tmp/.X" + std::to_string(n) + "-lock") || fs::exists("/tmp/.X11-unix/X" + std::to_string(n))) {
        continue;
      }
      const std::string log = std::string(SEIL_TEST_TMP) + "/teleop/xvfb.log";
      pid_ = test::start_shell("Xvfb :" + std::to_string(n) + " -screen 0 1280x720x24 -nolisten tcp", log);
      for (int i = 0; i < 100 && !fs::exists("/tmp/.X11-unix/X" + std::to_string(n)); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (fs::exists("/tmp/.X11-unix/X" + std::to_string(n))) {
        display_ = ":" + std::to_string(n);
        return;
      }
      test::kill_now(pid_);
      pid_ = -1;
    }
  }
  ~Xvfb() {
    if (pid_ > 0) {
      kill(-pid_, SIGTERM);
      test::wait_exit(pid_);
    }
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

const std::string kSeil = SEIL_BINARY;

TEST(TeleopCommand, ReplaysABlockInBowlEpisodeInTheWindowUnderXvfb) {
  fs::create_directories(std::string(SEIL_TEST_TMP) + "/teleop");
  Xvfb x;
  if (x.display().empty()) GTEST_SKIP() << "Xvfb is not installed (scripts/setup.sh installs xvfb)";
  const std::string dir = fresh_dir("window");
  Episode recorded;
  const std::string input = write_input(dir + "/input.txt", expert_input("block_in_bowl", 5, &recorded));
  const auto r = test::run_shell("DISPLAY=" + x.display() + " " + kSeil + " teleop --task block_in_bowl --input " +
                                     input + " --seed 5 --out " + dir + "/out --record-input " + dir +
                                     "/again.txt --screenshot " + dir + "/window.png",
                                 dir + "/err.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  const Episode stored = data::read_demo(dir + "/out/demos.h5", 0);
  ASSERT_EQ(stored.num_steps(), recorded.num_steps());
  for (std::size_t t = 0; t < stored.num_steps(); ++t) {
    EXPECT_EQ(stored.actions[t].dx, recorded.actions[t].dx) << t;
    EXPECT_EQ(stored.actions[t].dz, recorded.actions[t].dz) << t;
    EXPECT_EQ(stored.actions[t].p_open, recorded.actions[t].p_open) << t;
  }
  EXPECT_TRUE(stored.success);
  EXPECT_EQ(data::read_demo_header(dir + "/out/demos.h5").num_demos, 1);
  const auto summary = nlohmann::json::parse(test::read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["episodes"], 1);
  EXPECT_EQ(summary["task_successes"], 1);
  EXPECT_EQ(summary["ended"], "save");
  EXPECT_EQ(summary["steps"], static_cast<long>(recorded.num_steps()));
  EXPECT_GT(fs::file_size(dir + "/window.png"), 10000u);
  // What the session recorded is the input it replayed, to the byte.
  EXPECT_EQ(test::read_text(dir + "/again.txt"), test::read_text(input));
}

TEST(TeleopCommand, ScriptedInputRunsWithoutADisplayAndLiveInputNamesDisplay) {
  const std::string dir = fresh_dir("headless");
  Episode recorded;
  const std::string input = write_input(dir + "/input.txt", expert_input("block_in_bowl", 5, &recorded));
  const auto r = test::run_shell(
      "env -u DISPLAY " + kSeil + " teleop --task block_in_bowl --input " + input + " --seed 5 --out " + dir + "/out",
      dir + "/err.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(data::read_demo(dir + "/out/demos.h5", 0).num_steps(), recorded.num_steps());

  const auto live = test::run_shell("env -u DISPLAY " + kSeil + " teleop --task block_in_bowl --out " + dir + "/live",
                                    dir + "/err2.txt");
  EXPECT_EQ(live.status, 1);
  EXPECT_NE(live.err.find("DISPLAY is not set"), std::string::npos) << live.err;
  EXPECT_FALSE(fs::exists(dir + "/live/demos.h5"));
}

TEST(TeleopCommand, RecordWritesTheKeptEpisodesAsARecordingThatImportsToTheSameSteps) {
  const std::string dir = fresh_dir("record");
  Episode recorded;
  const std::vector<InputEvent> events = expert_input("block_in_bowl", 5, &recorded);
  jobs::TeleopOptions options;
  options.task = "block_in_bowl";
  options.input = write_input(dir + "/input.txt", events);
  options.seed = 5;
  options.camera_resolution = 128;
  options.window = false;
  options.out = dir + "/out";
  options.record = dir + "/recording";
  const jobs::TeleopSummary summary = jobs::run_teleop(options);
  EXPECT_EQ(summary.recording, options.record);
  EXPECT_FALSE(fs::exists(options.record + ".partial"));
  for (const char* file : {"recording.json", "cameras.json", "workspace.json", "sensor_model.json"}) {
    EXPECT_TRUE(fs::exists(options.record + "/" + file)) << file;
  }
  const jobs::ImportSummary imported = jobs::run_import(
      {options.record, options.record + "/cameras.json", options.record + "/workspace.json", dir + "/imported"});
  EXPECT_EQ(imported.episodes, 1);
  const Episode by_hand = data::read_demo(options.out + "/demos.h5", 0);
  const Episode from_recording = data::read_demo(dir + "/imported/demos.h5", 0);
  ASSERT_EQ(by_hand.num_steps(), recorded.num_steps());
  ASSERT_EQ(from_recording.actions.size(), by_hand.actions.size());
  ASSERT_EQ(from_recording.observations.size(), by_hand.observations.size());
  EXPECT_EQ(from_recording.success, by_hand.success);
  for (std::size_t t = 0; t < by_hand.observations.size(); ++t) {
    const RobotState &a = by_hand.observations[t].robot, &b = from_recording.observations[t].robot;
    EXPECT_NEAR(b.pose.x, a.pose.x, 1e-12) << t;  // the simulated base frame is the world frame
    EXPECT_NEAR(b.pose.yaw, a.pose.yaw, 1e-12) << t;
    EXPECT_EQ(b.holding, a.holding) << t;
    if (t < by_hand.actions.size()) {
      EXPECT_EQ(from_recording.actions[t].dx, by_hand.actions[t].dx) << t;
      EXPECT_EQ(from_recording.actions[t].p_open, by_hand.actions[t].p_open) << t;
    }
  }

  // Input that ends before any episode is kept writes no recording, and leaves no partial one.
  options.input = write_input(dir + "/short.txt", {events.begin(), events.begin() + 3});
  options.out = dir + "/out_short";
  options.record = dir + "/recording_short";
  EXPECT_TRUE(jobs::run_teleop(options).recording.empty());
  EXPECT_FALSE(fs::exists(options.record));
  EXPECT_FALSE(fs::exists(options.record + ".partial"));
}

TEST(TeleopCommand, UnknownEventInTheInputFileIsAOneLineErrorBeforeAnyOutput) {
  const std::string dir = fresh_dir("unknown");
  write_file(dir + "/input.txt", "0.1 move_x 1\n0.6 fly\n");
  const auto r = test::run_shell(
      "env -u DISPLAY " + kSeil + " teleop --task block_in_bowl --input " + dir + "/input.txt --out " + dir + "/out",
      dir + "/err.txt");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("seil: error: " + dir + "/input.txt: line 2: unknown event 'fly' (known: move_x"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(TeleopCommand, InputEndingMidEpisodeKeepsTheKeptEpisodesOnly) {
  const std::string dir = fresh_dir("input_end");
  Episode recorded;
  std::vector<InputEvent> events = expert_input("block_in_bowl", 5, &recorded);
  events.pop_back();  // no save: the input runs out in the second episode
  const double t = events.back().time_s;
  events.push_back({t + 0.1, EventKind::kMoveZ, 1.0});
  events.push_back({t + 0.7, EventKind::kRecord});
  const std::string input = write_input(dir + "/input.txt", events);
  const auto r = test::run_shell(
      "env -u DISPLAY " + kSeil + " teleop --task block_in_bowl --input " + input + " --seed 5 --out " + dir + "/out",
      dir + "/err.txt");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(data::read_demo_header(dir + "/out/demos.h5").num_demos, 1);
  const auto summary = nlohmann::json::parse(test::read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["ended"], "input_end");
  EXPECT_NE(r.err.find("the open episode (1 steps) was not kept"), std::string::npos) << r.err;
}

// A gamepad that plays the given events and then disappears, as one unplugged mid-episode.
class VanishingGamepad : public teleop::InputSource {
 public:
  explicit VanishingGamepad(std::vector<InputEvent> events) : script_(std::move(events)) {}
  std::vector<InputEvent> poll(double now_s) override {
    if (script_.finished()) throw Error("gamepad /dev/input/event7 (Test Pad) was lost: No such device");
    return script_.poll(now_s);
  }

 private:
  teleop::ScriptedInput script_;
};

TEST(TeleopCommand, AGamepadLostMidEpisodeKeepsWhatWasKeptAndSaysSo) {
  const std::string dir = fresh_dir("lost");
  Episode recorded;
  std::vector<InputEvent> events = expert_input("block_in_bowl", 5, &recorded);
  events.pop_back();  // no save: two steps into the second episode the gamepad goes
  const double t = events.back().time_s;
  events.push_back({t + 0.1, EventKind::kRecord});
  events.push_back({t + 0.2, EventKind::kRecord});
  jobs::TeleopOptions options;
  options.task = "block_in_bowl";
  options.seed = 5;
  options.out = dir + "/out";
  options.window = false;
  EXPECT_EQ(testing::error_of([&] { jobs::run_teleop(options, std::make_unique<VanishingGamepad>(events)); }),
            "gamepad /dev/input/event7 (Test Pad) was lost: No such device; the open episode (2 steps) is not saved, "
            "1 episodes kept in " +
                dir + "/out/demos.h5");
  ASSERT_EQ(data::read_demo_header(dir + "/out/demos.h5").num_demos, 1);
  EXPECT_EQ(data::read_demo(dir + "/out/demos.h5", 0).num_steps(), recorded.num_steps());
  const auto summary = nlohmann::json::parse(test::read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["ended"], "device_lost");
  EXPECT_EQ(summary["episodes"], 1);
}

}  // namespace
}  // namespace seil
