#pragma once
// A model of a real depth camera's flaws, for the simulator to stand in for a robot: what
// `seil collect --record` writes through (docs/robot.md, "The simulator as a robot").
//
//   sensor_model.json  {"noise_at_1m_m": 0.001, "edge_threshold_m": 0.01, "edge_dropout": 0.5,
//                       "depth_scale_m": 0.001}
//
// Structured-light and stereo cameras (RealSense, Kinect) measure depth with an error whose
// standard deviation grows with the square of the distance, lose returns where the depth jumps
// (an object's silhouette against the table), and report whole units of their depth scale.
#include <cstdint>
#include <string>

#include "seil/core/camera_frame.h"
#include "seil/core/depth_image.h"
#include "seil/data/json_fields.h"
#include "seil/sensors/calibration.h"

namespace seil::sensors {

struct SensorModel {
  double noise_at_1m_m = 0.001;    // standard deviation of the depth error at 1 m; sigma(z) = this * z^2
  double edge_threshold_m = 0.01;  // a pixel whose 4-neighbour is nearer or farther by more lies on an edge
  double edge_dropout = 0.5;       // probability that an edge pixel has no return
  double depth_scale_m = 0.001;    // metres per unit of the 16-bit image (cameras.json's depth_scale_m)

  // No noise and no dropout: only the quantisation to depth_scale_m remains.
  static SensorModel off();
};
template <class F>
void fields(SensorModel& s, F&& f) {
  f("noise_at_1m_m", s.noise_at_1m_m, 0.0, 0.1);
  f("edge_threshold_m", s.edge_threshold_m, 1e-4, 10.0);
  f("edge_dropout", s.edge_dropout, 0.0, 1.0);
  f("depth_scale_m", s.depth_scale_m, 1e-5, 0.01);
}
SEIL_JSON_FIELDS(SensorModel)

SensorModel parse_sensor_model(const nlohmann::json& j, const std::string& source);
SensorModel read_sensor_model_file(const std::string& path);

// The 16-bit image a real camera would give of `frame` (depth along its optical axis); `seed`
// makes the noise and the dropout reproducible. Depths beyond 65535 units are no return.
DepthImage sense_depth(const CameraFrame& frame, const SensorModel& model, std::uint64_t seed);

// A simulated camera as cameras.json describes it, with the robot's base frame B = W.
CameraCalibration calibration_of(const CameraFrame& frame, double depth_scale_m);

}  // namespace seil::sensors
