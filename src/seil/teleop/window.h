#pragma once
// The live view of `seil teleop`: MuJoCo's renderer in a GLFW window. On the left the scene
// from a camera that follows the gripper, with the target (a sphere) and the step space (a box
// of one action around the step's start); on the right the current projected observation with
// the pending action drawn on it; the step counter, the holding flag and the keys on screen.
// The keyboard's events come out of poll() in the same form as any other device's.
#include <memory>
#include <vector>

#include "seil/core/rgb_image.h"
#include "seil/teleop/input_event.h"
#include "seil/teleop/recorder.h"

namespace seil::teleop {

class Window {
 public:
  // Throws seil::Error naming DISPLAY when there is no X display to open the window on.
  explicit Window(const sim::Simulation& sim, int width = 1200, int height = 600);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // The keys pressed and released since the last call, as events at `now_s`; closing the
  // window is "save".
  std::vector<InputEvent> poll(double now_s);
  void draw(const Recorder& recorder);
  // Draws, and returns what the window shows.
  RgbImage screenshot(const Recorder& recorder);

  // The keys, as shown on screen: one line per event.
  static const char* key_help();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seil::teleop
