#include "seil/teleop/input_event.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "seil/core/error.h"

namespace seil::teleop {
namespace {

constexpr EventKind kAllKinds[] = {EventKind::kMoveX,   EventKind::kMoveY,   EventKind::kMoveZ,
                                   EventKind::kMoveYaw, EventKind::kRecord,  EventKind::kGrasp,
                                   EventKind::kSuccess, EventKind::kAbandon, EventKind::kSave};

}  // namespace

bool is_axis(EventKind kind) {
  return kind == EventKind::kMoveX || kind == EventKind::kMoveY || kind == EventKind::kMoveZ ||
         kind == EventKind::kMoveYaw;
}

const char* event_name(EventKind kind) {
  switch (kind) {
    case EventKind::kMoveX:
      return "move_x";
    case EventKind::kMoveY:
      return "move_y";
    case EventKind::kMoveZ:
      return "move_z";
    case EventKind::kMoveYaw:
      return "move_yaw";
    case EventKind::kRecord:
      return "record";
    case EventKind::kGrasp:
      return "grasp";
    case EventKind::kSuccess:
      return "success";
    case EventKind::kAbandon:
      return "abandon";
    case EventKind::kSave:
      return "save";
  }
  return "?";
}

EventKind event_kind(const std::string& name) {
  std::string known;
  for (EventKind kind : kAllKinds) {
    if (name == event_name(kind)) return kind;
    known += (known.empty() ? "" : ", ") + std::string(event_name(kind));
  }
  throw Error("unknown event '" + name + "' (known: " + known + ")");
}

std::vector<InputEvent> read_input_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the input file");
  std::vector<InputEvent> events;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path + ": line " + std::to_string(number) + ": ";
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string time_text, name;
    if (!(fields >> time_text)) continue;  // blank or comment
    InputEvent event;
    try {
      std::size_t used = 0;
      event.time_s = std::stod(time_text, &used);
      if (used != time_text.size()) throw std::invalid_argument(time_text);
    } catch (const std::exception&) {
      throw Error(where + "expected a time in seconds, got '" + time_text + "'");
    }
    if (!std::isfinite(event.time_s) || event.time_s < 0) throw Error(where + "time " + time_text + " is not >= 0");
    if (!events.empty() && event.time_s < events.back().time_s) {
      throw Error(where + "time " + time_text + " is before the previous event's");
    }
    if (!(fields >> name)) throw Error(where + "an event name must follow the time");
    try {
      event.kind = event_kind(name);
    } catch (const Error& e) {
      throw Error(where + e.what());
    }
    std::string value_text, extra;
    const bool has_value = static_cast<bool>(fields >> value_text);
    if (is_axis(event.kind)) {
      if (!has_value) throw Error(where + "'" + name + "' needs a value in [-1, 1]");
      try {
        std::size_t used = 0;
        event.value = std::stod(value_text, &used);
        if (used != value_text.size()) throw std::invalid_argument(value_text);
      } catch (const std::exception&) {
        throw Error(where + "'" + name + "' needs a value in [-1, 1], got '" + value_text + "'");
      }
      if (!(std::abs(event.value) <= 1.0)) {
        throw Error(where + "'" + name + "' needs a value in [-1, 1], got " + value_text);
      }
      if (fields >> extra) throw Error(where + "unexpected '" + extra + "' after the value");
    } else if (has_value) {
      throw Error(where + "'" + name + "' takes no value, got '" + value_text + "'");
    }
    events.push_back(event);
  }
  return events;
}

ScriptedInput::ScriptedInput(const std::string& path) : events_(read_input_file(path)) {}

std::vector<InputEvent> ScriptedInput::poll(double now_s) {
  std::vector<InputEvent> due;
  while (next_ < events_.size() && events_[next_].time_s <= now_s) due.push_back(events_[next_++]);
  return due;
}

std::string format_event(const InputEvent& event) {
  // Values in full, so that a replay sends the very same actions; times to the microsecond,
  // far finer than a tick.
  if (is_axis(event.kind)) return fmt::format("{:.6f} {} {:.17g}", event.time_s, event_name(event.kind), event.value);
  return fmt::format("{:.6f} {}", event.time_s, event_name(event.kind));
}

InputLog::InputLog(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "w")) {
  if (file_ == nullptr) throw Error(path + ": cannot write the input log");
  std::fputs("# seil teleop input: TIME_S EVENT [VALUE]\n", file_);
  std::fflush(file_);
}

InputLog::~InputLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void InputLog::write(const InputEvent& event) {
  if (std::fprintf(file_, "%s\n", format_event(event).c_str()) < 0 || std::fflush(file_) != 0) {
    throw Error(path_ + ": cannot write the input log");
  }
}

}  // namespace seil::teleop
