// The renderer needs a working headless OpenGL (EGL or OSMesa). The development and CI
// machines have both, so a missing one fails these tests instead of skipping them.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "seil/core/error.h"
#include "seil/core/rgb_image.h"
#include "seil/render/scene_renderer.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

constexpr double kBoxCentre_W[3] = {0.45, 0.0, 0.025};

// A checkered floor and one red 5 cm box; nothing else that could look red.
constexpr const char* kSceneXml = R"(<mujoco model="scene_renderer_test">
  <visual><global offwidth="640" offheight="640"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.7 0.7 0.7" width="64" height="64"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light pos="0.45 0 1.5" dir="0 0 -1" castshadow="true"/>
    <geom name="floor" type="plane" size="1 1 0.1" material="grid"/>
    <geom name="box" type="box" pos="0.45 0 0.025" size="0.025 0.025 0.025" rgba="1 0 0 1"/>
  </worldbody>
</mujoco>
)";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

class SceneRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path dir = fs::path(SEIL_TEST_TMP) / "scene_renderer";
    fs::create_directories(dir);
    const std::string path = (dir / "scene.xml").string();
    std::ofstream(path) << kSceneXml;
    char error[1000] = "";
    model_.reset(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
    ASSERT_NE(model_, nullptr) << error;
  }
  static void TearDownTestSuite() { model_.reset(); }

  void SetUp() override {
    ASSERT_NE(model_, nullptr);
    data_.reset(mj_makeData(model_.get()));
    mj_forward(model_.get(), data_.get());
  }

  static render::ViewPoint looking_at_box() {
    render::ViewPoint view;
    for (int i = 0; i < 3; ++i) view.lookat[i] = kBoxCentre_W[i];
    view.distance = 0.6;
    return view;
  }

  static std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
};

std::unique_ptr<mjModel, ModelDeleter> SceneRendererTest::model_;

// Mean colour of the (2r+1)^2 pixels around (row, col).
void mean_colour(const RgbImage& image, int row, int col, int r, double out[3]) {
  out[0] = out[1] = out[2] = 0;
  int n = 0;
  for (int y = row - r; y <= row + r; ++y) {
    for (int x = col - r; x <= col + r; ++x) {
      const std::uint8_t* p = image.pixel(y, x);
      for (int c = 0; c < 3; ++c) out[c] += p[c];
      ++n;
    }
  }
  for (int c = 0; c < 3; ++c) out[c] /= n;
}

bool reddish(const RgbImage& image, int row, int col) {
  double c[3];
  mean_colour(image, row, col, 1, c);
  // The box's sides are dim (about 100, 0, 0); the floor is grey or blue-grey.
  return c[0] > 60 && c[0] > 2 * std::max(c[1], c[2]) + 30;
}

// Where MuJoCo's free camera (mjv_updateCamera) images the world point p_W: the camera sits at
// lookat - distance * forward and has a vertical field of view of the model's vis.global.fovy.
void project(const render::ViewPoint& view, double fovy_deg, int width, int height, const double p_W[3], double& row,
             double& col) {
  const double az = view.azimuth_deg * M_PI / 180, el = view.elevation_deg * M_PI / 180;
  const double forward[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double up[3] = {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
  const double right[3] = {forward[1] * up[2] - forward[2] * up[1], forward[2] * up[0] - forward[0] * up[2],
                           forward[0] * up[1] - forward[1] * up[0]};
  double d[3];
  for (int i = 0; i < 3; ++i) d[i] = p_W[i] - (view.lookat[i] - view.distance * forward[i]);
  auto dot = [&](const double a[3]) { return a[0] * d[0] + a[1] * d[1] + a[2] * d[2]; };
  const double focal_px = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180);
  col = 0.5 * width + focal_px * dot(right) / dot(forward);
  row = 0.5 * height - focal_px * dot(up) / dot(forward);
}

TEST_F(SceneRendererTest, RendersTheBoxWhereTheCameraLooks) {
  render::SceneRenderer renderer(model_.get(), 160, 120);
  std::cout << "GL backend: " << renderer.backend() << std::endl;
  const RgbImage image = renderer.render(data_.get(), looking_at_box());
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 120);
  ASSERT_TRUE(image.valid());

  bool uniform = true;
  for (std::size_t i = 3; i < image.rgb.size() && uniform; ++i) uniform = image.rgb[i] == image.rgb[i % 3];
  EXPECT_FALSE(uniform);

  EXPECT_TRUE(reddish(image, 60, 80)) << "the box should fill the image centre";
  EXPECT_FALSE(reddish(image, 5, 5)) << "the corners show the floor";
  EXPECT_FALSE(reddish(image, 114, 154));
}

// An off-centre view checks the orientation (row 0 at the top, columns left to right) against
// the pinhole projection of the box centre.
TEST_F(SceneRendererTest, ImageMatchesThePinholeProjection) {
  const int width = 160, height = 120;
  render::SceneRenderer renderer(model_.get(), width, height);
  for (const auto& offset_W : {std::array<double, 3>{0, 0, 0.12}, std::array<double, 3>{0.08, 0.1, 0}}) {
    render::ViewPoint view = looking_at_box();
    for (int i = 0; i < 3; ++i) view.lookat[i] += offset_W[i];
    double row = 0, col = 0;
    project(view, model_->vis.global.fovy, width, height, kBoxCentre_W, row, col);
    ASSERT_GT(row, 10);
    ASSERT_LT(row, height - 10);
    ASSERT_GT(col, 10);
    ASSERT_LT(col, width - 10);
    ASSERT_GT(std::hypot(row - height / 2, col - width / 2), 20) << "the offset should move the box off-centre";
    const RgbImage image = renderer.render(data_.get(), view);
    EXPECT_TRUE(reddish(image, static_cast<int>(row), static_cast<int>(col)))
        << "box expected near row " << row << ", col " << col;
    EXPECT_FALSE(reddish(image, height / 2, width / 2));
    // The mirror image of the expected place, were the rows or columns flipped.
    EXPECT_FALSE(reddish(image, height - 1 - static_cast<int>(row), width - 1 - static_cast<int>(col)));
  }
}

TEST_F(SceneRendererTest, RenderingIsDeterministic) {
  render::SceneRenderer renderer(model_.get(), 160, 120);
  const RgbImage first = renderer.render(data_.get(), looking_at_box());
  const RgbImage second = renderer.render(data_.get(), looking_at_box());
  EXPECT_EQ(first.rgb, second.rgb);
}

TEST_F(SceneRendererTest, RenderersCanBeCreatedOneAfterAnother) {
  RgbImage first, second;
  {
    render::SceneRenderer renderer(model_.get(), 160, 120);
    first = renderer.render(data_.get(), looking_at_box());
  }
  {
    render::SceneRenderer renderer(model_.get(), 160, 120);
    second = renderer.render(data_.get(), looking_at_box());
  }
  EXPECT_EQ(first.rgb, second.rgb);
}

TEST_F(SceneRendererTest, TwoLiveRenderersTakeTurns) {
  render::SceneRenderer small(model_.get(), 80, 60);
  render::SceneRenderer large(model_.get(), 160, 120);
  const RgbImage a = small.render(data_.get(), looking_at_box());
  const RgbImage b = large.render(data_.get(), looking_at_box());
  const RgbImage c = small.render(data_.get(), looking_at_box());
  EXPECT_EQ(a.rgb, c.rgb);
  EXPECT_TRUE(reddish(b, 60, 80));
}

TEST_F(SceneRendererTest, SizeBeyondTheOffscreenBufferThrows) {
  EXPECT_THROW(render::SceneRenderer(model_.get(), 641, 100), Error);
  EXPECT_THROW(render::SceneRenderer(model_.get(), 100, 641), Error);
  EXPECT_THROW(render::SceneRenderer(model_.get(), 0, 100), Error);
  render::SceneRenderer largest(model_.get(), 640, 640);
  EXPECT_EQ(largest.render(data_.get(), looking_at_box()).width, 640);
}

// Each forced backend in a fresh process (the backend is chosen once per process); the child
// exits 0 only if it rendered the box with the backend asked for.
void render_with_forced_backend(const mjModel* model, const mjData* data, const char* backend) {
  setenv("SEIL_GL", backend, 1);
  render::SceneRenderer renderer(model, 160, 120);
  render::ViewPoint view;
  for (int i = 0; i < 3; ++i) view.lookat[i] = kBoxCentre_W[i];
  view.distance = 0.6;
  const RgbImage image = renderer.render(data, view);
  std::exit(std::strcmp(renderer.backend(), backend) == 0 && reddish(image, 60, 80) ? 0 : 1);
}

TEST_F(SceneRendererTest, ForcedEglWorks) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(render_with_forced_backend(model_.get(), data_.get(), "egl"), ::testing::ExitedWithCode(0), "");
}

TEST_F(SceneRendererTest, ForcedOsmesaWorks) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(render_with_forced_backend(model_.get(), data_.get(), "osmesa"), ::testing::ExitedWithCode(0), "");
}

// Pointing glvnd at no EGL vendor makes every EGL display fail, as on a machine without an EGL
// driver: the renderer must fall back to OSMesa in the same process.
TEST_F(SceneRendererTest, FallsBackToOsmesaWhenEglFails) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        unsetenv("SEIL_GL");
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/seil_no_egl_vendor.json", 1);
        render::SceneRenderer renderer(model_.get(), 160, 120);
        const RgbImage image = renderer.render(data_.get(), looking_at_box());
        std::exit(std::strcmp(renderer.backend(), "osmesa") == 0 && reddish(image, 60, 80) ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST_F(SceneRendererTest, UnknownForcedBackendThrows) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("SEIL_GL", "vulkan", 1);
        try {
          render::SceneRenderer renderer(model_.get(), 160, 120);
        } catch (const Error& e) {
          std::cerr << e.what() << std::endl;
          std::exit(3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "SEIL_GL must be 'egl' or 'osmesa'");
}

}  // namespace
}  // namespace seil
