#pragma once
// `seil teleop`: demonstrations by hand into DIR/demos.h5 (the file `seil collect` writes),
// with DIR/config.json and DIR/summary.json, and optionally into a recording
// (sensors/simulated_recording.h). A person drives the recorder (teleop/recorder.h)
// from the keyboard of the live window, a gamepad, or a scripted-input file; the file runs
// without a display too.
#include <cstdint>
#include <memory>
#include <string>

#include "seil/data/json_fields.h"
#include "seil/teleop/input_event.h"

namespace seil::jobs {

struct TeleopOptions {
  std::string task = "block_in_bowl";
  std::string out;
  std::string input = "keyboard";  // keyboard, gamepad, or a scripted-input file
  std::string gamepad_device;      // empty: the first gamepad under /dev/input
  std::string record_input;        // when set, every applied event is written there
  // Also writes the kept episodes in the recording format of a robot into this folder, through
  // the sensor model read from sensor_model (empty: its defaults), as `seil collect --record`.
  std::string record;
  std::string sensor_model;
  int episodes = 0;  // stop once this many are kept (0: at "save")
  std::uint64_t seed = 0;
  int camera_resolution = 256;
  bool window = true;      // false: no live view, even where a display exists (scripted input only)
  std::string screenshot;  // a PNG of the window as the session ends
};

struct TeleopSummary {
  std::string task;
  int episodes = 0;  // kept
  int abandoned = 0;
  long steps = 0;          // stored steps, over the kept episodes
  int task_successes = 0;  // kept episodes the task's own check agreed with
  double seconds = 0.0;
  std::string ended;      // save, episodes, input_end, device_lost
  std::string file;       // empty when no episode was kept
  std::string recording;  // the recording's folder; empty when none was asked for or none kept
};
template <class F>
void fields(TeleopSummary& s, F&& f) {
  f("task", s.task);
  f("episodes", s.episodes);
  f("abandoned", s.abandoned);
  f("steps", s.steps);
  f("task_successes", s.task_successes);
  f("seconds", s.seconds);
  f("ended", s.ended);
  f("file", s.file);
  f("recording", s.recording);
}
SEIL_JSON_FIELDS(TeleopSummary)

// Runs a session and returns its summary (also written to OUT/summary.json). A gamepad lost
// mid-episode ends the session: the kept episodes are written, the open one is not, and the
// call throws seil::Error saying so. `source`, when given, replaces the device options.input
// names (a program driving the recorder itself); it runs on the replay clock.
TeleopSummary run_teleop(const TeleopOptions& options, std::unique_ptr<teleop::InputSource> source = nullptr);

}  // namespace seil::jobs
