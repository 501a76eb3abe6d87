#include "seil/sensors/sensor_model.h"

#include <algorithm>
#include <cmath>

#include "seil/core/rng.h"
#include "seil/data/json_file.h"

namespace seil::sensors {

SensorModel SensorModel::off() {
  SensorModel m;
  m.noise_at_1m_m = 0.0;
  m.edge_dropout = 0.0;
  return m;
}

SensorModel parse_sensor_model(const nlohmann::json& j, const std::string& source) {
  data::check_keys(j, source, "", data::field_names<SensorModel>(), {});
  return data::parse_fields<SensorModel>(j, source);
}

SensorModel read_sensor_model_file(const std::string& path) {
  return parse_sensor_model(data::read_json_file(path, "the sensor model"), path);
}

DepthImage sense_depth(const CameraFrame& frame, const SensorModel& model, std::uint64_t seed) {
  const int w = frame.K.width, h = frame.K.height;
  DepthImage image;
  image.width = w;
  image.height = h;
  image.units.assign(static_cast<std::size_t>(w) * h, 0);
  Rng rng(seed);
  const auto depth = [&](int r, int c) { return frame.depth_m[static_cast<std::size_t>(r) * w + c]; };
  const auto on_edge = [&](int r, int c, float z) {
    const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
    for (int n = 0; n < 4; ++n) {
      const int rr = r + dr[n], cc = c + dc[n];
      if (rr < 0 || rr >= h || cc < 0 || cc >= w) continue;
      if (std::abs(depth(rr, cc) - z) > model.edge_threshold_m) return true;  // a neighbour with no return too
    }
    return false;
  };
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const float z = depth(r, c);
      if (!(z > 0.0f)) continue;
      // Every pixel draws the same two numbers, so that one pixel's fate does not shift another's.
      const double noise = rng.normal(), drop = rng.uniform();
      if (model.edge_dropout > 0.0 && drop < model.edge_dropout && on_edge(r, c, z)) continue;
      const double sensed = z + model.noise_at_1m_m * z * z * noise;
      const double units = std::round(sensed / model.depth_scale_m);
      if (units >= 1.0 && units <= 65535.0)
        image.units[static_cast<std::size_t>(r) * w + c] = static_cast<std::uint16_t>(units);
    }
  }
  return image;
}

CameraCalibration calibration_of(const CameraFrame& frame, double depth_scale_m) {
  CameraCalibration c;
  c.name = frame.name;
  c.width = frame.K.width;
  c.height = frame.K.height;
  c.fx = frame.K.fx;
  c.fy = frame.K.fy;
  c.cx = frame.K.cx - 0.5;  // OpenCV's convention: pixel centres at whole numbers
  c.cy = frame.K.cy - 0.5;
  c.depth_scale_m = depth_scale_m;
  c.depth_range_m = {0.01, 65535 * depth_scale_m};
  const Eigen::Matrix4d X = frame.X_WC.matrix();
  c.X_BC.clear();
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) c.X_BC.push_back(X(r, col));
  }
  return c;
}

}  // namespace seil::sensors
