#pragma once
// The simulator as a robot: simulated episodes written in the recording format
// (recording.h), their depth through a real camera's flaws (sensor_model.h), with the
// cameras.json and workspace.json that `seil import` needs beside them:
//
//   RECORDING/recording.json, cameras.json, workspace.json, sensor_model.json, episode_0000/ ...
//
// The robot's base frame is the world frame, and the workspace's crop box covers what the
// simulated cameras see, so that an import fuses what the simulator would have fused. The
// recording is built in RECORDING.partial and takes RECORDING's place only when finished:
// an earlier recording stays whole until then.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "seil/core/episode.h"
#include "seil/sensors/calibration.h"
#include "seil/sensors/sensor_model.h"

namespace seil::sensors {

// The workspace of a simulated recording: the crop box around the simulated scene (table top at
// z = 0, centred at (0.45, 0), 1 m square, up to the simulator's 0.25 m cut), no synthetic floor
// (the simulated table is wider than the cameras' view).
WorkspaceCalibration simulated_workspace();

class SimulatedRecording {
 public:
  SimulatedRecording(std::string dir, std::string task, SensorModel model);
  ~SimulatedRecording();  // an unfinished recording's folder is removed
  SimulatedRecording(const SimulatedRecording&) = delete;
  SimulatedRecording& operator=(const SimulatedRecording&) = delete;

  // Episode k of the recording, its noise drawn from the episode's seed.
  void add(const Episode& episode);
  void finish();

 private:
  std::string dir_, partial_, task_;
  SensorModel model_;
  int episodes_ = 0;
  bool finished_ = false;
};

// What `--record DIR [--sensor-model FILE]` asks of a job. The sensor model is read (and a bad
// file refused) when the job checks its input, before any output; the recording is opened with
// the job's other outputs, and is none when DIR is empty.
struct RecordingRequest {
  std::string dir, sensor_model_file;
  SensorModel sensor_model() const;  // FILE without DIR is an error
  std::unique_ptr<SimulatedRecording> open(const std::string& task, const SensorModel& model) const;
};

}  // namespace seil::sensors
