#include "seil/render/scene_renderer.h"

#include <cstring>
#include <string>

#include "seil/core/error.h"
#include "seil/render/gl_context.h"

namespace seil::render {
namespace {

constexpr int kMaxGeoms = 2000;  // visual geoms per frame: the scenes have tens

void check_size(const mjModel* model, int width, int height) {
  if (model == nullptr) throw Error("SceneRenderer: null model");
  const int max_width = model->vis.global.offwidth;
  const int max_height = model->vis.global.offheight;
  if (width <= 0 || height <= 0 || width > max_width || height > max_height) {
    throw Error("SceneRenderer: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 1x1.." + std::to_string(max_width) + "x" + std::to_string(max_height) +
                " (the model's <visual><global offwidth offheight>)");
  }
}

}  // namespace

SceneRenderer::SceneRenderer(const mjModel* model, int width, int height)
    : model_(model), width_(width), height_(height) {
  check_size(model, width, height);
  gl_ = std::make_unique<GlContext>();
  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  camera_.type = mjCAMERA_FREE;
  mjv_makeScene(model_, &scene_, kMaxGeoms);
  // The smallest font atlas: these pictures carry no text overlays.
  mjr_makeContext(model_, &context_, mjFONTSCALE_50);
  // Defensive: the buffer MuJoCo made must hold the image even if the driver gave less than asked.
  if (context_.offWidth < width_ || context_.offHeight < height_) {
    const std::string got = std::to_string(context_.offWidth) + "x" + std::to_string(context_.offHeight);
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    throw Error("SceneRenderer: the offscreen buffer is only " + got + " pixels");
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  readback_.resize(static_cast<std::size_t>(width_) * height_ * 3);
}

SceneRenderer::~SceneRenderer() {
  // MuJoCo frees GL objects of the context that is current, which may be another renderer's.
  try {
    gl_->make_current();
  } catch (...) {
    // The context is going away anyway; its objects go with it.
  }
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void SceneRenderer::set_shadows(bool on) { scene_.flags[mjRND_SHADOW] = on ? 1 : 0; }

const char* SceneRenderer::backend() const { return gl_->backend_name(); }

RgbImage SceneRenderer::render(const mjData* data, const ViewPoint& view) {
  if (data == nullptr) throw Error("SceneRenderer::render: null data");
  gl_->make_current();
  for (int i = 0; i < 3; ++i) camera_.lookat[i] = view.lookat[i];
  camera_.distance = view.distance;
  camera_.azimuth = view.azimuth_deg;
  camera_.elevation = view.elevation_deg;

  // mjv_updateScene takes a mutable mjData but does not change the simulation state.
  mjv_updateScene(model_, const_cast<mjData*>(data), &option_, /*pert=*/nullptr, &camera_, mjCAT_ALL, &scene_);
  const mjrRect viewport = {0, 0, width_, height_};
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(readback_.data(), /*depth=*/nullptr, viewport, &context_);

  // OpenGL's rows start at the bottom; RgbImage's at the top.
  RgbImage image = RgbImage::blank(width_, height_);
  const std::size_t row_bytes = static_cast<std::size_t>(width_) * 3;
  for (int row = 0; row < height_; ++row) {
    std::memcpy(image.rgb.data() + row * row_bytes, readback_.data() + (height_ - 1 - row) * row_bytes, row_bytes);
  }
  return image;
}

}  // namespace seil::render
