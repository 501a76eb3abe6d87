#include "seil/teleop/gamepad.h"

#include <fcntl.h>
#include <libevdev/libevdev.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "seil/core/error.h"

namespace seil::teleop {
namespace {

// Sticks rest near, not at, their centre: values within this fraction of full travel are 0.
constexpr double kDeadZone = 0.15;

struct AxisBinding {
  unsigned code;
  EventKind kind;
  double sign;  // stick up (negative evdev values) moves +x and +z
};
constexpr AxisBinding kAxes[] = {{ABS_Y, EventKind::kMoveX, -1.0},
                                 {ABS_X, EventKind::kMoveY, -1.0},
                                 {ABS_RY, EventKind::kMoveZ, -1.0},
                                 {ABS_RX, EventKind::kMoveYaw, -1.0}};

struct ButtonBinding {
  unsigned code;
  EventKind kind;
};
constexpr ButtonBinding kButtons[] = {{BTN_SOUTH, EventKind::kRecord},
                                      {BTN_EAST, EventKind::kGrasp},
                                      {BTN_NORTH, EventKind::kSuccess},
                                      {BTN_WEST, EventKind::kAbandon},
                                      {BTN_START, EventKind::kSave}};

bool is_gamepad(libevdev* dev) {
  return libevdev_has_event_code(dev, EV_ABS, ABS_X) && libevdev_has_event_code(dev, EV_ABS, ABS_Y) &&
         libevdev_has_event_code(dev, EV_KEY, BTN_SOUTH);
}

}  // namespace

Gamepad::Gamepad(const std::string& device) {
  std::vector<std::string> candidates;
  if (!device.empty()) {
    candidates.push_back(device);
  } else {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/dev/input", ec)) {
      if (entry.path().filename().string().rfind("event", 0) == 0) candidates.push_back(entry.path().string());
    }
    std::sort(candidates.begin(), candidates.end());
  }
  for (const std::string& path : candidates) {
    const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
      if (!device.empty()) throw Error(path + ": cannot open the gamepad: " + std::strerror(errno));
      continue;
    }
    libevdev* dev = nullptr;
    if (libevdev_new_from_fd(fd, &dev) == 0 && is_gamepad(dev)) {
      fd_ = fd, dev_ = dev, device_ = path;
      name_ = libevdev_get_name(dev) != nullptr ? libevdev_get_name(dev) : "";
      return;
    }
    if (dev != nullptr) libevdev_free(dev);
    close(fd);
    if (!device.empty()) throw Error(path + ": not a gamepad (no sticks or no south button)");
  }
  throw Error("no gamepad found under /dev/input (event devices with sticks and a south button)");
}

Gamepad::~Gamepad() {
  if (dev_ != nullptr) libevdev_free(dev_);
  if (fd_ >= 0) close(fd_);
}

std::vector<InputEvent> Gamepad::poll(double now_s) {
  std::vector<InputEvent> events;
  input_event ev;
  while (true) {
    const int rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_NORMAL, &ev);
    if (rc == -EAGAIN) break;
    if (rc == LIBEVDEV_READ_STATUS_SYNC) {
      // The kernel's buffer overflowed: catch up on the state, then read on normally.
      while (libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_SYNC, &ev) == LIBEVDEV_READ_STATUS_SYNC) {
      }
      continue;
    }
    if (rc < 0) {
      throw Error("gamepad " + device_ + " (" + name_ + ") was lost: " + std::strerror(-rc));
    }
    if (ev.type == EV_ABS) {
      for (int i = 0; i < 4; ++i) {
        if (ev.code != kAxes[i].code) continue;
        const input_absinfo* info = libevdev_get_abs_info(dev_, ev.code);
        const double centre = 0.5 * (info->minimum + info->maximum), half = 0.5 * (info->maximum - info->minimum);
        double v = half > 0 ? (ev.value - centre) / half : 0.0;
        v = std::abs(v) < kDeadZone ? 0.0 : std::clamp(v, -1.0, 1.0) * kAxes[i].sign;
        if (v != last_axis_[i]) events.push_back({now_s, kAxes[i].kind, v});
        last_axis_[i] = v;
      }
    } else if (ev.type == EV_KEY && ev.value == 1) {
      for (const ButtonBinding& b : kButtons) {
        if (ev.code == b.code) events.push_back({now_s, b.kind, 0.0});
      }
    }
  }
  return events;
}

}  // namespace seil::teleop
