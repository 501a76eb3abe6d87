#include "seil/sensors/recording.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "seil/core/error.h"
#include "seil/data/json_file.h"
#include "seil/imageio/depth_png.h"

namespace seil::sensors {
namespace {

namespace fs = std::filesystem;

// One line of steps.jsonl as a step: `where` names the file and the line's step.
RobotState read_step(const std::string& line, const std::string& path, std::size_t t, std::optional<Action>* action) {
  const std::string where = path + ": step " + std::to_string(t);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    // Python's json module writes NaN and Infinity, which JSON does not have.
    const bool nan = line.find("NaN") != std::string::npos || line.find("Infinity") != std::string::npos;
    throw Error(where + ": not valid JSON" +
                (nan ? " (NaN and Infinity are not JSON numbers: a pose must be finite)" : "") + " (" + e.what() + ")");
  }
  const RecordedStep s = data::parse_fields<RecordedStep>(j, where);
  if (s.step != static_cast<long>(t)) {
    throw Error(where + ": field 'step': expected " + std::to_string(t) + " (steps are numbered in order), got " +
                std::to_string(s.step));
  }
  if (s.pose.size() != 4) {
    throw Error(where + ": field 'pose': expected [x, y, z, yaw], got " + std::to_string(s.pose.size()) + " numbers");
  }
  if (!(s.opening >= 0.0 && s.opening <= 1.0)) {
    throw Error(where + ": field 'opening': expected a number from 0 to 1, got " + std::to_string(s.opening));
  }
  if (s.action) {
    if (s.action->size() != 5) {
      throw Error(where + ": field 'action': expected [p_open, dx, dy, dz, dyaw], got " +
                  std::to_string(s.action->size()) + " numbers");
    }
    const auto& a = *s.action;
    *action = Action{a[0], a[1], a[2], a[3], a[4]};
  } else {
    action->reset();
  }
  return RobotState{Pose{s.pose[0], s.pose[1], s.pose[2], s.pose[3]}, s.opening, s.holding};
}

}  // namespace

RecordingInfo read_recording_info(const std::string& recording) {
  const std::string path = recording + "/recording.json";
  const nlohmann::json j = data::read_json_file(path, "the recording's description");
  if (!j.is_object() || !j.contains("task")) throw file_error(path, "task", "missing");
  return data::parse_fields<RecordingInfo>(j, path);
}

void write_recording_info(const std::string& recording, const RecordingInfo& info) {
  fs::create_directories(recording);
  data::write_json(recording + "/recording.json", info);
}

std::vector<std::string> recording_episodes(const std::string& recording) {
  std::error_code error;
  if (!fs::is_directory(recording, error)) throw Error(recording + ": not a folder (expected a recording)");
  std::vector<std::string> episodes;
  for (const auto& entry : fs::directory_iterator(recording)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.rfind("episode_", 0) == 0) episodes.push_back(entry.path().string());
  }
  std::sort(episodes.begin(), episodes.end());
  if (episodes.empty()) throw Error(recording + ": no episode_* folder (docs/robot.md describes a recording)");
  return episodes;
}

std::string depth_png_path(const std::string& episode_dir, const std::string& camera, std::size_t step) {
  return fmt::format("{}/{}/{:06d}.png", episode_dir, camera, step);
}

RecordedEpisode read_recorded_episode(const std::string& episode_dir) {
  RecordedEpisode episode;
  const std::string info_path = episode_dir + "/episode.json";
  const nlohmann::json info = data::read_json_file(info_path, "the episode's outcome");
  if (!info.is_object() || !info.contains("success")) throw file_error(info_path, "success", "missing");
  if (!info["success"].is_boolean()) {
    throw file_error(info_path, "success", "expected true or false, got " + data::json_excerpt(info["success"]));
  }
  episode.success = info["success"].get<bool>();

  const std::string path = episode_dir + "/steps.jsonl";
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read the episode's steps");
  std::string line;
  bool ended = false;  // a line without an action was seen: it must be the last
  for (std::size_t t = 0; std::getline(in, line); ++t) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      --t;
      continue;
    }
    if (ended) {
      throw Error(path + ": step " + std::to_string(t - 1) +
                  ": field 'action': missing, but only the last line (the final observation) may lack one");
    }
    std::optional<Action> action;
    episode.states_B.push_back(read_step(line, path, t, &action));
    if (action) {
      episode.actions.push_back(*action);
    } else {
      ended = true;
    }
  }
  if (!ended) {
    throw Error(path + ": the last line (the final observation, step " + std::to_string(episode.states_B.size() - 1) +
                ") has an action: the observation after it is missing");
  }
  if (episode.actions.empty()) throw Error(path + ": expected at least two lines (one action), got one");
  return episode;
}

void write_recorded_episode(const std::string& episode_dir, const RecordedEpisode& episode,
                            const std::vector<std::string>& cameras,
                            const std::vector<std::vector<DepthImage>>& depth) {
  for (const std::string& camera : cameras) fs::create_directories(episode_dir + "/" + camera);
  data::write_json(episode_dir + "/episode.json", nlohmann::json{{"success", episode.success}});
  std::string lines;
  for (std::size_t t = 0; t < episode.states_B.size(); ++t) {
    const RobotState& s = episode.states_B[t];
    RecordedStep step{static_cast<long>(t), {s.pose.x, s.pose.y, s.pose.z, s.pose.yaw}, s.opening, s.holding, {}};
    if (t < episode.actions.size()) {
      const Action& a = episode.actions[t];
      step.action = std::vector<double>{a.p_open, a.dx, a.dy, a.dz, a.dyaw};
    }
    nlohmann::json j = step;
    if (!step.action) j.erase("action");  // the final observation
    lines += j.dump() + "\n";
    for (std::size_t c = 0; c < cameras.size(); ++c)
      imageio::write_depth_png(depth_png_path(episode_dir, cameras[c], t), depth[t][c]);
  }
  data::write_text_file(episode_dir + "/steps.jsonl", lines);
}

}  // namespace seil::sensors
