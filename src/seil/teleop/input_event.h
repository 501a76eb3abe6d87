#pragma once
// What a person does to demonstrate: the four motion axes held at a value, and the recorder's
// buttons (spec: the reference's gamepad recorder). Every device (keyboard, gamepad, a scripted
// file) turns its input into these events, so that the recorder never knows which one it was.
//
// The scripted-input file, one event per line, '#' starting a comment:
//   TIME_S NAME [VALUE]      e.g. "0.25 move_x 1", "0.75 move_x 0", "0.8 record"
// TIME_S is seconds since the start (non-decreasing); VALUE, for the axes only, is in [-1, 1]
// and holds until the axis' next event.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace seil::teleop {

enum class EventKind {
  kMoveX,    // world x, metres (value in [-1, 1] times the recorder's speed)
  kMoveY,    // world y
  kMoveZ,    // world z
  kMoveYaw,  // yaw about world z
  kRecord,   // store the step from its start pose to the target and start the next
  kGrasp,    // toggle the gripper's opening command
  kSuccess,  // end the episode as a success and keep it
  kAbandon,  // drop the episode
  kSave,     // write the kept episodes and stop
};

struct InputEvent {
  double time_s = 0.0;
  EventKind kind = EventKind::kRecord;
  double value = 0.0;  // axes only
};

bool is_axis(EventKind kind);
const char* event_name(EventKind kind);
// Throws seil::Error naming the known events for an unknown name.
EventKind event_kind(const std::string& name);

// Where events come from. poll() returns, in order, the events up to time `now_s` that it has
// not returned yet; finished() is true once a source will return nothing more (the end of a
// scripted file). A device that is lost throws seil::Error from poll().
class InputSource {
 public:
  virtual ~InputSource() = default;
  virtual std::vector<InputEvent> poll(double now_s) = 0;
  virtual bool finished() const { return false; }
};

// A scripted-input file, read whole up front: a bad line is an error before anything runs
// ("FILE: line N: ...").
class ScriptedInput : public InputSource {
 public:
  explicit ScriptedInput(const std::string& path);
  explicit ScriptedInput(std::vector<InputEvent> events) : events_(std::move(events)) {}
  std::vector<InputEvent> poll(double now_s) override;
  bool finished() const override { return next_ >= events_.size(); }
  const std::vector<InputEvent>& events() const { return events_; }

 private:
  std::vector<InputEvent> events_;
  std::size_t next_ = 0;
};

std::vector<InputEvent> read_input_file(const std::string& path);
std::string format_event(const InputEvent& event);

// Writes events as they happen in the scripted-input format, each line flushed, so that a
// session that ends abruptly keeps its input up to its last event.
class InputLog {
 public:
  explicit InputLog(const std::string& path);
  ~InputLog();
  InputLog(const InputLog&) = delete;
  InputLog& operator=(const InputLog&) = delete;
  void write(const InputEvent& event);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace seil::teleop
