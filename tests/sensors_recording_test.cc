#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "error_of.h"
#include "seil/imageio/depth_png.h"
#include "seil/sensors/recording.h"

namespace seil {
namespace {

namespace fs = std::filesystem;
using testing::error_of;

std::string fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "sensors_recording" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

sensors::RecordedEpisode two_step_episode() {
  sensors::RecordedEpisode e;
  e.success = true;
  e.states_B = {RobotState{Pose{-0.5, 0.01, 0.1, 0.25}, 1.0, false}, RobotState{Pose{-0.49, 0.0, 0.09, 0.2}, 0.5, true},
                RobotState{Pose{-0.48, 0.0, 0.1, 0.2}, 0.0, true}};
  e.actions = {Action{1.0, 0.01, -0.01, -0.01, -0.05}, Action{0.0, 0.01, 0.0, 0.01, 0.0}};
  return e;
}

std::vector<std::vector<DepthImage>> images(std::size_t steps) {
  std::vector<std::vector<DepthImage>> depth(steps);
  for (std::size_t t = 0; t < steps; ++t) {
    for (int c = 0; c < 2; ++c) {
      DepthImage image{5, 3, {}};
      for (int i = 0; i < 15; ++i) image.units.push_back(static_cast<std::uint16_t>(1000 * c + 100 * t + i * 4099));
      depth[t].push_back(image);
    }
  }
  return depth;
}

TEST(Recording, RoundTripsAnEpisode) {
  const std::string dir = fresh_dir("round_trip");
  sensors::write_recording_info(dir, sensors::RecordingInfo{"block_in_bowl"});
  const sensors::RecordedEpisode want = two_step_episode();
  const auto depth = images(3);
  sensors::write_recorded_episode(dir + "/episode_0001", want, {"left", "right"}, depth);
  EXPECT_EQ(sensors::read_recording_info(dir).task, "block_in_bowl");
  ASSERT_EQ(sensors::recording_episodes(dir), std::vector<std::string>{dir + "/episode_0001"});
  const sensors::RecordedEpisode got = sensors::read_recorded_episode(dir + "/episode_0001");
  EXPECT_TRUE(got.success);
  ASSERT_EQ(got.states_B.size(), 3u);
  ASSERT_EQ(got.actions.size(), 2u);
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_EQ(got.states_B[t].pose.x, want.states_B[t].pose.x);
    EXPECT_EQ(got.states_B[t].pose.yaw, want.states_B[t].pose.yaw);
    EXPECT_EQ(got.states_B[t].opening, want.states_B[t].opening);
    EXPECT_EQ(got.states_B[t].holding, want.states_B[t].holding);
  }
  EXPECT_EQ(got.actions[1].dz, 0.01);
  EXPECT_EQ(got.actions[0].dyaw, -0.05);
  // 16-bit depth, value for value, at the documented path.
  EXPECT_EQ(imageio::read_depth_png(dir + "/episode_0001/right/000002.png").units, depth[2][1].units);
  // The last line, the final observation, has no action.
  std::ifstream in(dir + "/episode_0001/steps.jsonl");
  std::string line, last;
  while (std::getline(in, line)) last = line;
  EXPECT_EQ(last, R"({"holding":true,"opening":0.0,"pose":[-0.48,0.0,0.1,0.2],"step":2})");
}

void write_steps(const std::string& dir, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir + "/episode.json") << R"({"success": true})";
  std::ofstream(dir + "/steps.jsonl") << text;
}

TEST(Recording, BadStepsNameTheFileStepAndField) {
  const std::string dir = fresh_dir("bad");
  const std::string a = R"("action": [1, 0, 0, 0, 0])";
  const std::string path = dir + "/steps.jsonl";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0], " + a + "}\n{\"step\": 1, \"pose\": [0, 0, NaN, 0]}\n",
       path + ": step 1: not valid JSON (NaN and Infinity are not JSON numbers: a pose must be finite)"},
      {"{\"step\": 0, \"pose\": [0, null, 0.1, 0], " + a + "}\n{\"step\": 1, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 0: field 'pose/1': expected a finite number, got null"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1], " + a + "}\n{\"step\": 1, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 0: field 'pose': expected [x, y, z, yaw], got 3 numbers"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0], " + a + "}\n{\"step\": 2, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 1: field 'step': expected 1 (steps are numbered in order), got 2"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0], \"action\": [1, 0, 0]}\n{\"step\": 1, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 0: field 'action': expected [p_open, dx, dy, dz, dyaw], got 3 numbers"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0]}\n{\"step\": 1, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 0: field 'action': missing, but only the last line (the final observation) may lack one"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0], " + a + "}\n",
       path + ": the last line (the final observation, step 0) has an action: the observation after it is missing"},
      {"{\"step\": 0, \"pose\": [0, 0, 0.1, 0], \"opening\": 2, " + a + "}\n{\"step\": 1, \"pose\": [0, 0, 0, 0]}\n",
       path + ": step 0: field 'opening': expected a number from 0 to 1, got 2.000000"},
  };
  for (const Case& c : cases) {
    write_steps(dir, c.text);
    const std::string message = error_of([&] { sensors::read_recorded_episode(dir); });
    EXPECT_EQ(message.substr(0, c.message.size()), c.message) << message;
  }
  std::ofstream(dir + "/episode.json") << R"({"success": "yes"})";
  EXPECT_EQ(error_of([&] { sensors::read_recorded_episode(dir); }),
            dir + "/episode.json: field 'success': expected true or false, got \"yes\"");
}

TEST(Recording, ARecordingNeedsEpisodesAndATask) {
  const std::string dir = fresh_dir("empty");
  EXPECT_EQ(error_of([&] { sensors::recording_episodes(dir); }),
            dir + ": no episode_* folder (docs/robot.md describes a recording)");
  std::ofstream(dir + "/recording.json") << "{}";
  EXPECT_EQ(error_of([&] { sensors::read_recording_info(dir); }), dir + "/recording.json: field 'task': missing");
}

}  // namespace
}  // namespace seil
