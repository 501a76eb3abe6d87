#include "seil/teleop/window.h"

#include <GLFW/glfw3.h>
#include <dlfcn.h>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "seil/core/action.h"
#include "seil/core/error.h"
#include "seil/obs/projection.h"
#include "seil/viz/observation_picture.h"

namespace seil::teleop {
namespace {

struct KeyBinding {
  int key;
  EventKind kind;
  double value;  // while held, for an axis; 0 on release
};

// Up is forward (+x) and left is +y, as for a person standing behind the robot.
constexpr KeyBinding kKeys[] = {
    {GLFW_KEY_UP, EventKind::kMoveX, 1.0},      {GLFW_KEY_DOWN, EventKind::kMoveX, -1.0},
    {GLFW_KEY_LEFT, EventKind::kMoveY, 1.0},    {GLFW_KEY_RIGHT, EventKind::kMoveY, -1.0},
    {GLFW_KEY_PAGE_UP, EventKind::kMoveZ, 1.0}, {GLFW_KEY_PAGE_DOWN, EventKind::kMoveZ, -1.0},
    {GLFW_KEY_Q, EventKind::kMoveYaw, 1.0},     {GLFW_KEY_E, EventKind::kMoveYaw, -1.0},
    {GLFW_KEY_SPACE, EventKind::kRecord, 0.0},  {GLFW_KEY_G, EventKind::kGrasp, 0.0},
    {GLFW_KEY_ENTER, EventKind::kSuccess, 0.0}, {GLFW_KEY_BACKSPACE, EventKind::kAbandon, 0.0},
    {GLFW_KEY_ESCAPE, EventKind::kSave, 0.0},
};

void on_glfw_error(int, const char* message) { std::fprintf(stderr, "glfw: %s\n", message); }

}  // namespace

const char* Window::key_help() {
  return "arrows   move x, y\n"
         "PgUp/Dn  move z\n"
         "Q / E    turn\n"
         "space    record step\n"
         "G        grasp / open\n"
         "enter    success: keep\n"
         "bkspace  abandon\n"
         "esc      save and exit";
}

struct Window::Impl {
  GLFWwindow* window = nullptr;
  const mjModel* model = nullptr;
  mjvScene scene;
  mjrContext context;
  mjvOption option;
  mjvCamera camera;
  std::vector<InputEvent> pending;
  bool closed_reported = false;
  int drawn_obs_steps = -1;
  int drawn_obs_episode = -1;
  ObservationImage observation;

  // Draws the scene, the observation and the text into the back buffer; copies it out when
  // `readback_to` is given.
  void render(const Recorder& recorder, RgbImage* readback_to);

  static void on_key(GLFWwindow* w, int key, int, int action, int) {
    auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
    if (action == GLFW_REPEAT) return;
    for (const KeyBinding& b : kKeys) {
      if (b.key != key) continue;
      if (is_axis(b.kind)) {
        self->pending.push_back({0.0, b.kind, action == GLFW_PRESS ? b.value : 0.0});
      } else if (action == GLFW_PRESS) {
        self->pending.push_back({0.0, b.kind, 0.0});
      }
    }
  }
};

Window::Window(const sim::Simulation& sim, int width, int height) : impl_(std::make_unique<Impl>()) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    throw Error(
        "seil teleop: no display: DISPLAY is not set, so the live window cannot open (--input FILE runs "
        "without one)");
  }
  glfwSetErrorCallback(on_glfw_error);
  if (glfwInit() != GLFW_TRUE) throw Error(std::string("seil teleop: cannot open DISPLAY '") + display + "'");
  glfwWindowHint(GLFW_SAMPLES, 4);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  impl_->window = glfwCreateWindow(width, height, "seil teleop", nullptr, nullptr);
  if (impl_->window == nullptr) {
    glfwTerminate();
    throw Error(std::string("seil teleop: cannot open a GL window on DISPLAY '") + display + "'");
  }
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(1);
  // MuJoCo looks its GL entry points up through whichever platform library is globally
  // visible (render/gl_context.h); GLFW opened libGL privately, so publish it.
  dlopen("libGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
  glfwSetWindowUserPointer(impl_->window, impl_.get());
  glfwSetKeyCallback(impl_->window, &Impl::on_key);

  impl_->model = sim.model();
  mjv_defaultScene(&impl_->scene);
  mjr_defaultContext(&impl_->context);
  mjv_defaultOption(&impl_->option);
  mjv_defaultCamera(&impl_->camera);
  mjv_makeScene(impl_->model, &impl_->scene, 2000);
  mjr_makeContext(impl_->model, &impl_->context, mjFONTSCALE_150);
  impl_->camera.type = mjCAMERA_FREE;
  impl_->camera.distance = 0.55;
  impl_->camera.azimuth = 0;  // looking along +x: screen up and left are +x and +y, as the arrows
  impl_->camera.elevation = -50;
}

Window::~Window() {
  mjr_freeContext(&impl_->context);
  mjv_freeScene(&impl_->scene);
  if (impl_->window != nullptr) glfwDestroyWindow(impl_->window);
  glfwTerminate();
}

std::vector<InputEvent> Window::poll(double now_s) {
  glfwPollEvents();
  if (glfwWindowShouldClose(impl_->window) && !impl_->closed_reported) {
    impl_->closed_reported = true;
    impl_->pending.push_back({0.0, EventKind::kSave, 0.0});
  }
  std::vector<InputEvent> events;
  events.swap(impl_->pending);
  for (InputEvent& e : events) e.time_s = now_s;
  return events;
}

void Window::draw(const Recorder& recorder) {
  impl_->render(recorder, nullptr);
  glfwSwapBuffers(impl_->window);
}

RgbImage Window::screenshot(const Recorder& recorder) {
  RgbImage picture;
  impl_->render(recorder, &picture);
  glfwSwapBuffers(impl_->window);
  return picture;
}

void Window::Impl::render(const Recorder& recorder, RgbImage* readback_to) {
  Impl& w = *this;
  glfwMakeContextCurrent(w.window);
  const sim::Simulation& sim = recorder.env().sim();
  const RobotState robot = sim.robot_state();
  const Pose& target = recorder.target();
  const Pose& start = recorder.step_start();
  for (int i = 0; i < 3; ++i) w.camera.lookat[i] = (&robot.pose.x)[i];
  w.camera.lookat[2] = std::max(0.05, robot.pose.z - 0.05);

  mjv_updateScene(w.model, const_cast<mjData*>(sim.data()), &w.option, nullptr, &w.camera, mjCAT_ALL, &w.scene);
  const ActionLimits& limits = sim.config().limits;
  auto add_geom = [&w](int type, const mjtNum size[3], const mjtNum pos[3], const float rgba[4]) {
    if (w.scene.ngeom >= w.scene.maxgeom) return;
    mjvGeom* g = w.scene.geoms + w.scene.ngeom++;
    mjv_initGeom(g, type, size, pos, nullptr, rgba);
    g->category = mjCAT_DECOR;
  };
  const mjtNum box_size[3] = {limits.dpos_m, limits.dpos_m, limits.dpos_m};
  const mjtNum box_pos[3] = {start.x, start.y, start.z};
  const float box_rgba[4] = {0.3f, 0.6f, 1.0f, 0.15f};
  add_geom(mjGEOM_BOX, box_size, box_pos, box_rgba);
  const mjtNum dot_size[3] = {0.006, 0.006, 0.006};
  const mjtNum dot_pos[3] = {target.x, target.y, target.z};
  const float dot_rgba[4] = {recorder.opening_command() > 0.5 ? 0.2f : 1.0f,
                             recorder.opening_command() > 0.5 ? 0.9f : 0.2f, 0.2f, 0.9f};
  add_geom(mjGEOM_SPHERE, dot_size, dot_pos, dot_rgba);

  int fb_width = 0, fb_height = 0;
  glfwGetFramebufferSize(w.window, &fb_width, &fb_height);
  const int side = std::min(fb_height, fb_width / 2);
  const mjrRect full{0, 0, fb_width, fb_height};
  const mjrRect scene_rect{0, 0, fb_width - side, fb_height};
  mjr_render(scene_rect, &w.scene, &w.context);

  // The observation of the step's start state: what the policy would see when choosing it.
  const Episode& episode = recorder.episode();
  if (w.drawn_obs_steps != static_cast<int>(episode.num_steps()) || w.drawn_obs_episode != recorder.episode_index()) {
    const Observation& now = episode.observations.back();
    w.observation = obs::project(state_cloud(now, FusionOptions{}), now.robot);
    w.drawn_obs_steps = static_cast<int>(episode.num_steps());
    w.drawn_obs_episode = recorder.episode_index();
  }
  const int scale = std::max(1, side / w.observation.size);
  RgbImage picture = viz::observation_picture(w.observation, scale, 0.25f);
  viz::draw_action(&picture, normalize(recorder.pending_action(), limits), robot.holding);
  // OpenGL's rows run bottom-up.
  std::vector<unsigned char> flipped(picture.rgb.size());
  const std::size_t row_bytes = static_cast<std::size_t>(picture.width) * 3;
  for (int r = 0; r < picture.height; ++r) {
    std::copy_n(picture.rgb.data() + r * row_bytes, row_bytes, flipped.data() + (picture.height - 1 - r) * row_bytes);
  }
  const mjrRect obs_rect{fb_width - picture.width, fb_height - picture.height, picture.width, picture.height};
  mjr_drawPixels(flipped.data(), nullptr, obs_rect, &w.context);

  const std::string status = fmt::format(
      "{}\n{} / {}\n{}\n{}\n{}\n{} kept, {} abandoned", recorder.episode_index() + 1, recorder.env().steps(),
      recorder.env().max_steps(), robot.holding ? "yes" : "no", recorder.opening_command() > 0.5 ? "open" : "close",
      recorder.task_success() ? "holds" : "not yet", recorder.kept(), recorder.abandoned());
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, scene_rect, "episode\nstep\nholding\ngripper command\ntask check\n",
              status.c_str(), &w.context);
  mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, scene_rect, key_help(), nullptr, &w.context);
  mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, {fb_width - side, 0, side, fb_height - picture.height},
              "observation: +x down, +y right", nullptr, &w.context);

  if (readback_to == nullptr) return;
  *readback_to = RgbImage::blank(fb_width, fb_height);
  std::vector<unsigned char> readback(static_cast<std::size_t>(fb_width) * fb_height * 3);
  mjr_readPixels(readback.data(), nullptr, full, &w.context);
  for (int r = 0; r < fb_height; ++r) {
    std::copy_n(readback.data() + static_cast<std::size_t>(fb_height - 1 - r) * fb_width * 3,
                static_cast<std::size_t>(fb_width) * 3, readback_to->pixel(r, 0));
  }
}

}  // namespace seil::teleop
