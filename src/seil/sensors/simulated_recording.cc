#include "seil/sensors/simulated_recording.h"

#include <fmt/format.h>

#include <filesystem>

#include "seil/core/error.h"
#include "seil/core/rng.h"
#include "seil/data/json_file.h"
#include "seil/sensors/recording.h"

namespace seil::sensors {
namespace fs = std::filesystem;

WorkspaceCalibration simulated_workspace() {
  WorkspaceCalibration w;
  w.crop = {{-0.05, 0.95}, {-0.5, 0.5}, {-0.1, 0.25}};
  w.table_height = 0.0;
  w.floor.enabled = false;
  return w;
}

SensorModel RecordingRequest::sensor_model() const {
  if (sensor_model_file.empty()) return SensorModel{};
  if (dir.empty()) throw Error("--sensor-model " + sensor_model_file + " needs --record");
  return read_sensor_model_file(sensor_model_file);
}

std::unique_ptr<SimulatedRecording> RecordingRequest::open(const std::string& task, const SensorModel& model) const {
  if (dir.empty()) return nullptr;
  return std::make_unique<SimulatedRecording>(dir, task, model);
}

SimulatedRecording::SimulatedRecording(std::string dir, std::string task, SensorModel model)
    : dir_(std::move(dir)), partial_(dir_ + ".partial"), task_(std::move(task)), model_(model) {
  std::error_code ec;
  fs::remove_all(partial_, ec);  // a killed collection's leftovers
  fs::create_directories(partial_, ec);
  if (ec) throw Error(partial_ + ": cannot create the recording's folder: " + ec.message());
  write_recording_info(partial_, RecordingInfo{task_});
  data::write_json(partial_ + "/sensor_model.json", model_);
  data::write_json(partial_ + "/workspace.json", simulated_workspace());
}

SimulatedRecording::~SimulatedRecording() {
  if (finished_) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void SimulatedRecording::add(const Episode& episode) {
  if (episode.observations.empty()) throw Error("simulated recording: an episode without observations");
  const std::vector<CameraFrame>& first = episode.observations.front().frames;
  std::vector<std::string> names;
  for (const CameraFrame& f : first) names.push_back(f.name);
  if (episodes_ == 0) {
    CameraSet cameras;
    for (const CameraFrame& f : first) cameras.cameras.push_back(calibration_of(f, model_.depth_scale_m));
    data::write_json(partial_ + "/cameras.json", cameras);
  }
  RecordedEpisode recorded;
  recorded.success = episode.success;
  recorded.actions = episode.actions;
  std::vector<std::vector<DepthImage>> depth;
  for (std::size_t t = 0; t < episode.observations.size(); ++t) {
    const Observation& o = episode.observations[t];
    recorded.states_B.push_back(o.robot);
    std::vector<DepthImage> images;
    for (std::size_t c = 0; c < o.frames.size(); ++c) {
      images.push_back(sense_depth(o.frames[c], model_, derive_seed(episode.seed, t * o.frames.size() + c)));
    }
    depth.push_back(std::move(images));
  }
  write_recorded_episode(fmt::format("{}/episode_{:04d}", partial_, episodes_), recorded, names, depth);
  ++episodes_;
}

void SimulatedRecording::finish() {
  if (episodes_ == 0) throw Error(dir_ + ": a recording needs at least one episode");
  // A folder cannot replace another in one rename: the earlier recording steps aside first
  // and is removed only once the new one is in place.
  const std::string earlier = dir_ + ".earlier";
  std::error_code ec;
  fs::remove_all(earlier, ec);
  if (fs::exists(dir_)) fs::rename(dir_, earlier, ec);
  if (!ec) fs::rename(partial_, dir_, ec);
  if (ec) throw Error(dir_ + ": cannot move the finished recording into place: " + ec.message());
  finished_ = true;
  fs::remove_all(earlier, ec);
}

}  // namespace seil::sensors
