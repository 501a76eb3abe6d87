#include <gtest/gtest.h>

#include "error_of.h"
#include "seil/sensors/calibration.h"

namespace seil {
namespace {

using testing::error_of;

nlohmann::json good_camera() {
  return {{"name", "front"},
          {"width", 640},
          {"height", 480},
          {"fx", 600.0},
          {"fy", 601.0},
          {"cx", 319.5},
          {"cy", 239.5},
          {"depth_scale_m", 0.001},
          {"X_BC", {0, -1, 0, 0.1, -1, 0, 0, 0.2, 0, 0, -1, 1.0, 0, 0, 0, 1}}};
}
nlohmann::json good_cameras() { return {{"cameras", {good_camera()}}}; }

nlohmann::json good_workspace() {
  return {{"crop", {{"x", {-0.727, -0.327}}, {"y", {-0.205, 0.195}}, {"z", {-0.1, 0.2}}}},
          {"table_height", -0.075},
          {"floor", {{"below_table_m", 0.02}, {"margin_m", 0.2}}}};
}

TEST(Calibration, ReadsCamerasWithOpenCvPrincipalPoint) {
  const sensors::CameraSet set = sensors::parse_cameras(good_cameras(), "cameras.json");
  ASSERT_EQ(set.cameras.size(), 1u);
  const sensors::CameraCalibration& c = set.cameras[0];
  EXPECT_EQ(c.name, "front");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.depth_range_m, (std::vector<double>{0.1, 3.0}));  // the default
  const CameraIntrinsics K = c.intrinsics();
  EXPECT_DOUBLE_EQ(K.cx, 320.0);  // seil's pixel centres sit at + 0.5
  EXPECT_DOUBLE_EQ(K.cy, 240.0);
  EXPECT_DOUBLE_EQ(c.pose_BC().translation().z(), 1.0);
  EXPECT_DOUBLE_EQ(c.pose_BC().rotation()(0, 1), -1.0);
}

TEST(Calibration, WorldFrameMovesCropCentreAndTable) {
  const sensors::WorkspaceCalibration w = sensors::parse_workspace(good_workspace(), "workspace.json");
  const Eigen::Vector3d centre_B(-0.527, -0.005, -0.075);
  EXPECT_LT((w.X_WB() * centre_B - Eigen::Vector3d(0.45, 0.0, 0.0)).norm(), 1e-12);
  EXPECT_TRUE(w.X_WB().linear().isIdentity());
  EXPECT_EQ(w.outliers.neighbours, 50);  // defaults where the file is silent
  EXPECT_DOUBLE_EQ(w.floor.spacing_m, 0.004);
}

// Each edit of a good file, and the one-line message it must give.
struct Bad {
  const char* what;
  std::function<void(nlohmann::json&)> edit;
  std::string message;
};

TEST(Calibration, BadCameraFilesNameTheFileAndField) {
  const std::vector<Bad> cases = {
      {"missing fx", [](nlohmann::json& j) { j["cameras"][0].erase("fx"); },
       "cameras.json: field 'cameras/0/fx': missing"},
      {"wrong type", [](nlohmann::json& j) { j["cameras"][0]["width"] = "640"; },
       "cameras.json: field 'cameras/0/width': expected an integer"},
      {"zero focal", [](nlohmann::json& j) { j["cameras"][0]["fy"] = 0.0; },
       "cameras.json: field 'cameras/0/fy': must be positive, got 0.000000"},
      {"negative focal", [](nlohmann::json& j) { j["cameras"][0]["fx"] = -5.0; },
       "cameras.json: field 'cameras/0/fx': must be positive, got -5.000000"},
      {"non-finite focal", [](nlohmann::json& j) { j["cameras"][0]["fx"] = nullptr; },
       "cameras.json: field 'cameras/0/fx': expected a finite number, got null"},
      {"scaled X_BC", [](nlohmann::json& j) { j["cameras"][0]["X_BC"][0] = 2.0; },
       "cameras.json: field 'cameras/0/X_BC': not a rigid transform: its rotation part is not orthonormal"},
      {"mirrored X_BC",
       [](nlohmann::json& j) { j["cameras"][0]["X_BC"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1}; },
       "cameras.json: field 'cameras/0/X_BC': not a rigid transform: its rotation part is a reflection"},
      {"short X_BC",
       [](nlohmann::json& j) {
         j["cameras"][0]["X_BC"] = {1, 0, 0};
       },
       "cameras.json: field 'cameras/0/X_BC': expected 16 numbers (4 x 4, row-major), got 3"},
      {"bad last row", [](nlohmann::json& j) { j["cameras"][0]["X_BC"][15] = 2.0; },
       "cameras.json: field 'cameras/0/X_BC': last row must be (0, 0, 0, 1)"},
      {"zero width", [](nlohmann::json& j) { j["cameras"][0]["width"] = 0; },
       "cameras.json: field 'cameras/0/width': expected 1 to 16384 pixels, got 0"},
      {"twice", [](nlohmann::json& j) { j["cameras"].push_back(j["cameras"][0]); },
       "cameras.json: field 'cameras/1/name': \"front\" appears twice"},
      {"no cameras", [](nlohmann::json& j) { j["cameras"] = nlohmann::json::array(); },
       "cameras.json: field 'cameras': expected a non-empty array"},
      {"unknown key", [](nlohmann::json& j) { j["cameras"][0]["fov"] = 1.0; },
       "cameras.json: field 'cameras/0/fov': not a key of this file's format"},
      {"bad range",
       [](nlohmann::json& j) {
         j["cameras"][0]["depth_range_m"] = {2.0, 1.0};
       },
       "cameras.json: field 'cameras/0/depth_range_m': expected [lo, hi] with lo < hi"},
  };
  for (const Bad& c : cases) {
    nlohmann::json j = good_cameras();
    c.edit(j);
    const std::string message = error_of([&] { sensors::parse_cameras(j, "cameras.json"); });
    EXPECT_EQ(message.rfind(c.message, 0), 0u) << c.what << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(Calibration, BadWorkspaceFilesNameTheFileAndField) {
  const std::vector<Bad> cases = {
      {"no crop", [](nlohmann::json& j) { j.erase("crop"); }, "workspace.json: field 'crop': missing"},
      {"no table", [](nlohmann::json& j) { j.erase("table_height"); }, "workspace.json: field 'table_height': missing"},
      {"no z", [](nlohmann::json& j) { j["crop"].erase("z"); }, "workspace.json: field 'crop/z': missing"},
      {"reversed",
       [](nlohmann::json& j) {
         j["crop"]["x"] = {0.5, 0.1};
       },
       "workspace.json: field 'crop/x': expected [lo, hi] with lo < hi, got [0.5,0.1]"},
      {"wrong type", [](nlohmann::json& j) { j["table_height"] = "low"; },
       "workspace.json: field 'table_height': expected a finite number, got \"low\""},
      {"floor typo", [](nlohmann::json& j) { j["floor"]["spacing"] = 0.01; },
       "workspace.json: field 'floor/spacing': not a key of this file's format"},
      {"zero spacing", [](nlohmann::json& j) { j["floor"]["spacing_m"] = 0.0; },
       "workspace.json: field 'floor/spacing_m': must be positive"},
      {"neighbours",
       [](nlohmann::json& j) {
         j["outliers"] = {{"neighbours", -1}};
       },
       "workspace.json: field 'outliers/neighbours': expected 0 (no outlier removal) to 1000, got -1"},
  };
  for (const Bad& c : cases) {
    nlohmann::json j = good_workspace();
    c.edit(j);
    const std::string message = error_of([&] { sensors::parse_workspace(j, "workspace.json"); });
    EXPECT_EQ(message.rfind(c.message, 0), 0u) << c.what << ": " << message;
  }
}

}  // namespace
}  // namespace seil
