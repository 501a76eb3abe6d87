#pragma once
// A gamepad through the Linux evdev interface (libevdev), mapped as the reference's PS4
// recorder: left stick x/y, right stick vertical z, right stick horizontal yaw; south button
// (cross) records, east (circle) grasps, north (triangle) success, west (square) abandon,
// start (options) saves. A gamepad that disappears makes poll() throw seil::Error naming it.
#include <string>
#include <vector>

#include "seil/teleop/input_event.h"

struct libevdev;

namespace seil::teleop {

class Gamepad : public InputSource {
 public:
  // `device` is an evdev node (/dev/input/eventN); empty: the first one with sticks and a
  // south button. Throws seil::Error when none is found or it cannot be opened.
  explicit Gamepad(const std::string& device = "");
  ~Gamepad() override;
  Gamepad(const Gamepad&) = delete;
  Gamepad& operator=(const Gamepad&) = delete;

  std::vector<InputEvent> poll(double now_s) override;
  const std::string& device() const { return device_; }
  const std::string& name() const { return name_; }

 private:
  std::string device_, name_;
  int fd_ = -1;
  ::libevdev* dev_ = nullptr;
  double last_axis_[4] = {0, 0, 0, 0};
};

}  // namespace seil::teleop
