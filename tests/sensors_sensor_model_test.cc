#include <gtest/gtest.h>

#include <cmath>

#include "error_of.h"
#include "seil/core/pose.h"
#include "seil/sensors/sensor_model.h"

namespace seil {
namespace {

using testing::error_of;

// A w x h frame seeing a flat wall at depth z, and a nearer square in its middle when `step` > 0.
CameraFrame wall(int w, int h, float z, float step = 0.0f) {
  CameraFrame f;
  f.name = "cam";
  f.K = CameraIntrinsics{w, h, 100.0, 100.0, w / 2.0, h / 2.0};
  f.X_WC.translation() = Eigen::Vector3d(0.45, 0.0, 1.0);
  f.X_WC.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  f.depth_m.assign(static_cast<std::size_t>(w) * h, z);
  for (int r = h / 4; r < 3 * h / 4; ++r) {
    for (int c = w / 4; c < 3 * w / 4; ++c) f.depth_m[static_cast<std::size_t>(r) * w + c] = z - step;
  }
  f.segments.assign(f.depth_m.size(), 1);
  return f;
}

TEST(SensorModel, OffOnlyQuantises) {
  CameraFrame f = wall(8, 6, 0.8004f);
  f.depth_m[3] = 0.0f;  // no return stays none
  const DepthImage image = sensors::sense_depth(f, sensors::SensorModel::off(), 1);
  ASSERT_EQ(image.width, 8);
  ASSERT_EQ(image.height, 6);
  EXPECT_EQ(image.units[3], 0);
  for (std::size_t i = 0; i < image.units.size(); ++i) {
    if (i != 3) {
      EXPECT_EQ(image.units[i], 800) << i;
    }
  }
}

TEST(SensorModel, NoiseGrowsWithTheSquareOfDepth) {
  sensors::SensorModel m = sensors::SensorModel::off();
  m.noise_at_1m_m = 0.002;
  m.depth_scale_m = 0.0001;
  const auto spread = [&](float z) {
    const DepthImage image = sensors::sense_depth(wall(200, 200, z), m, 3);
    double sum2 = 0.0;
    for (std::uint16_t u : image.units) sum2 += std::pow(u * m.depth_scale_m - z, 2);
    return std::sqrt(sum2 / image.units.size());
  };
  EXPECT_NEAR(spread(1.0f), 0.002, 0.0001);
  EXPECT_NEAR(spread(2.0f), 0.008, 0.0004);
}

TEST(SensorModel, EdgesLoseReturnsAndTheRestIsKept) {
  sensors::SensorModel m = sensors::SensorModel::off();
  m.edge_dropout = 1.0;
  m.edge_threshold_m = 0.01;
  const int w = 40, h = 40;
  const DepthImage image = sensors::sense_depth(wall(w, h, 1.0f, 0.1f), m, 5);
  const auto inside = [&](int r, int c) { return r >= h / 4 && r < 3 * h / 4 && c >= w / 4 && c < 3 * w / 4; };
  std::size_t missing = 0;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      // On an edge: a 4-neighbour across the square's border.
      bool edge = false;
      const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
      for (int n = 0; n < 4; ++n) {
        const int rr = r + dr[n], cc = c + dc[n];
        if (rr >= 0 && rr < h && cc >= 0 && cc < w && inside(rr, cc) != inside(r, c)) edge = true;
      }
      const std::uint16_t u = image.units[static_cast<std::size_t>(r) * w + c];
      missing += u == 0;
      EXPECT_EQ(u, edge ? 0 : inside(r, c) ? 900 : 1000) << r << " " << c;
    }
  }
  // The square's 20 x 20 border inside and the 4 x 20 rows and columns just outside it.
  EXPECT_EQ(missing, 76u + 80u);

  m.edge_dropout = 0.5;
  const DepthImage half = sensors::sense_depth(wall(w, h, 1.0f, 0.1f), m, 5);
  std::size_t half_missing = 0;
  for (std::uint16_t u : half.units) half_missing += u == 0;
  EXPECT_GT(half_missing, 40u);
  EXPECT_LT(half_missing, 120u);
}

TEST(SensorModel, TheSameSeedGivesTheSameImage) {
  const sensors::SensorModel m;
  const CameraFrame f = wall(30, 20, 0.9f, 0.05f);
  EXPECT_EQ(sensors::sense_depth(f, m, 9).units, sensors::sense_depth(f, m, 9).units);
  EXPECT_NE(sensors::sense_depth(f, m, 9).units, sensors::sense_depth(f, m, 10).units);
}

TEST(SensorModel, ASimulatedCameraIsDescribedAsCamerasJsonWouldBe) {
  const CameraFrame f = wall(64, 48, 1.0f);
  const sensors::CameraCalibration c = sensors::calibration_of(f, 0.001);
  EXPECT_EQ(c.name, "cam");
  EXPECT_EQ(c.cx, 31.5);  // OpenCV's pixel centres
  const CameraIntrinsics K = c.intrinsics();
  EXPECT_EQ(K.cx, f.K.cx);
  EXPECT_EQ(K.cy, f.K.cy);
  EXPECT_TRUE(c.pose_BC().isApprox(f.X_WC, 1e-15));
  // The calibration reader takes it as it is.
  const sensors::CameraSet set = sensors::parse_cameras(nlohmann::json(sensors::CameraSet{{c}}), "cameras.json");
  EXPECT_EQ(set.cameras.size(), 1u);
}

TEST(SensorModel, BadFilesNameTheField) {
  EXPECT_EQ(error_of([] {
              sensors::parse_sensor_model(nlohmann::json{{"noise_at_1m", 0.001}}, "m.json");
            }),
            "m.json: field 'noise_at_1m': not a key of this file's format");
  EXPECT_EQ(error_of([] {
              sensors::parse_sensor_model(nlohmann::json{{"edge_dropout", 1.5}}, "m.json");
            }),
            "m.json: field 'edge_dropout': expected a number from 0 to 1, got 1.5");
  const sensors::SensorModel m = sensors::parse_sensor_model(nlohmann::json{{"noise_at_1m_m", 0.0}}, "m.json");
  EXPECT_EQ(m.noise_at_1m_m, 0.0);
  EXPECT_EQ(m.edge_dropout, sensors::SensorModel{}.edge_dropout);
}

}  // namespace
}  // namespace seil
