#pragma once
// Colour pictures of a MuJoCo scene for videos and figures, rendered offscreen by MuJoCo's own
// OpenGL renderer in a headless context (gl_context.h). Not used for observations: those come
// from the ray-cast depth cameras (depth_camera.h), which need no OpenGL.
#include <mujoco/mujoco.h>

#include <memory>
#include <vector>

#include "seil/core/rgb_image.h"

namespace seil::render {

class GlContext;

// A free camera orbiting a point, in MuJoCo's mjvCamera terms. World frame W, metres, degrees.
struct ViewPoint {
  double lookat[3] = {0.45, 0.0, 0.05};  // the point looked at, W
  double distance = 1.1;                 // from the camera to lookat
  double azimuth_deg = 150;              // about W's +z, 0 = the camera looks along +x
  double elevation_deg = -35;            // negative = the camera looks down
};

class SceneRenderer {
 public:
  // `model` must outlive the renderer. width and height are pixels, at most the model's
  // <visual><global offwidth offheight>. Creates the GL context (and chooses the process's GL
  // backend on first use); throws seil::Error when that fails or the size is out of range.
  SceneRenderer(const mjModel* model, int width, int height);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The scene in `data` (positions as of its last mj_forward / mj_step) seen from `view`.
  // Deterministic: the same data and view give the same bytes.
  RgbImage render(const mjData* data, const ViewPoint& view);

  // Shadows are on by default (MuJoCo's default); turning them off roughly halves the cost.
  void set_shadows(bool on);

  int width() const { return width_; }
  int height() const { return height_; }
  // "egl" or "osmesa".
  const char* backend() const;

 private:
  const mjModel* model_;
  int width_;
  int height_;
  std::unique_ptr<GlContext> gl_;  // declared before the scene state: destroyed after it
  mjvScene scene_;
  mjrContext context_;
  mjvOption option_;
  mjvCamera camera_;
  std::vector<unsigned char> readback_;  // bottom-up rows, as OpenGL returns them
};

}  // namespace seil::render
