#pragma once
// Recorded episodes: the on-disk form a robot-side program writes without seil (any language
// with a JSON and a 16-bit PNG writer), and `seil import` reads (docs/robot.md):
//
//   RECORDING/recording.json           {"task": "block_in_bowl"}
//   RECORDING/episode_0000/episode.json {"success": true}
//   RECORDING/episode_0000/steps.jsonl  one line per observation t = 0..N, in order:
//     {"step": t, "pose": [x, y, z, yaw], "opening": 1.0, "holding": false,
//      "action": [p_open, dx, dy, dz, dyaw]}
//     pose in the base frame B (metres, radians); the last line, the final observation,
//     has no "action"
//   RECORDING/episode_0000/<camera>/<t, 6 digits>.png   16-bit depth, one per camera (cameras.json)
//
// Episodes are the folders whose names start with "episode_", in name order. Every reader
// throws seil::Error naming the file, the step and the field.
#include <optional>
#include <string>
#include <vector>

#include "seil/core/action.h"
#include "seil/core/depth_image.h"
#include "seil/core/episode.h"
#include "seil/data/json_fields.h"

namespace seil::sensors {

struct RecordingInfo {
  std::string task;  // a seil task name lets `seil train` evaluate the policy in simulation
};
template <class F>
void fields(RecordingInfo& s, F&& f) {
  f("task", s.task);
}
SEIL_JSON_FIELDS(RecordingInfo)

// One line of steps.jsonl.
struct RecordedStep {
  long step = -1;
  std::vector<double> pose;  // x, y, z, yaw in B
  double opening = 1.0;      // measured open ratio in [0, 1]
  bool holding = false;
  std::optional<std::vector<double>> action;  // p_open, dx, dy, dz, dyaw (metres, radians)
};
template <class F>
void fields(RecordedStep& s, F&& f) {
  f("step", s.step);
  f("pose", s.pose);
  f("opening", s.opening);
  f("holding", s.holding);
  f("action", s.action);
}
SEIL_JSON_FIELDS(RecordedStep)

// An episode's robot side: N + 1 states (base frame), N actions, the outcome.
struct RecordedEpisode {
  bool success = false;
  std::vector<RobotState> states_B;
  std::vector<Action> actions;
};

// RECORDING/recording.json.
RecordingInfo read_recording_info(const std::string& recording);
void write_recording_info(const std::string& recording, const RecordingInfo& info);
// The episode folders, in name order (throws if there is none).
std::vector<std::string> recording_episodes(const std::string& recording);
// EPISODE/CAMERA/000042.png.
std::string depth_png_path(const std::string& episode_dir, const std::string& camera, std::size_t step);

// EPISODE/episode.json and EPISODE/steps.jsonl, checked: poses, openings and actions finite,
// steps numbered 0, 1, ..., every line but the last with an action, at least one action.
RecordedEpisode read_recorded_episode(const std::string& episode_dir);
// Writes an episode as a robot-side program would: depth[t][c] is camera c's image at
// observation t, for the cameras named in `cameras` (folders created as needed).
void write_recorded_episode(const std::string& episode_dir, const RecordedEpisode& episode,
                            const std::vector<std::string>& cameras, const std::vector<std::vector<DepthImage>>& depth);

}  // namespace seil::sensors
