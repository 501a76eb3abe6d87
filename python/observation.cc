#include "observation.h"

#include <algorithm>
#include <array>
#include <cstring>

#include "seil/core/error.h"

namespace seil::python {

namespace {

std::vector<double> numbers(const py::handle& values, std::size_t count, const char* what) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
  if (!array || static_cast<std::size_t>(array.size()) != count) {
    throw Error(std::string(what) + " must be " + std::to_string(count) + " numbers" +
                (array ? ", got " + std::to_string(array.size()) : std::string()));
  }
  return std::vector<double>(array.data(), array.data() + count);
}

}  // namespace

Action action_of(const py::handle& action) {
  const std::vector<double> a = numbers(action, 5, "action (p_open, dx, dy, dz, dyaw)");
  return Action{a[0], a[1], a[2], a[3], a[4]};
}

py::array_t<double> action_array(const Action& a) {
  py::array_t<double> out(5);
  double* d = out.mutable_data();
  d[0] = a.p_open;
  d[1] = a.dx;
  d[2] = a.dy;
  d[3] = a.dz;
  d[4] = a.dyaw;
  return out;
}

PointCloud cloud_of(const py::array_t<float, py::array::c_style | py::array::forcecast>& cloud) {
  if (cloud.ndim() != 2 || cloud.shape(1) != 3) throw Error("cloud must be an N x 3 array of points (metres)");
  PointCloud out;
  const std::size_t n = static_cast<std::size_t>(cloud.shape(0));
  out.p_W.resize(n);
  std::memcpy(static_cast<void*>(out.p_W.data()), cloud.data(), n * 3 * sizeof(float));
  out.segments.assign(n, kSegmentUnlabelled);
  return out;
}

py::array_t<float> cloud_array(const PointCloud& cloud) {
  py::array_t<float> out({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  std::memcpy(out.mutable_data(), static_cast<const void*>(cloud.p_W.data()), cloud.size() * 3 * sizeof(float));
  return out;
}

RobotState robot_of(const py::handle& pose, double opening, bool holding) {
  const std::vector<double> p = numbers(pose, 4, "pose (x, y, z, yaw)");
  return RobotState{Pose{p[0], p[1], p[2], p[3]}, opening, holding};
}

py::array_t<float> image_array(const ObservationImage& image) {
  const py::ssize_t n = image.size;
  py::array_t<float> out({py::ssize_t{2}, n, n});
  float* d = out.mutable_data();
  std::copy(image.depth_m.begin(), image.depth_m.end(), d);
  std::fill(d + n * n, d + 2 * n * n, image.holding);
  return out;
}

py::dict observation_dict(const Observation& observation, const PointCloud& cloud, const ObservationImage& image) {
  py::dict d;
  const std::vector<CameraFrame>& frames = observation.frames;
  const py::ssize_t cameras = static_cast<py::ssize_t>(frames.size());
  const py::ssize_t h = cameras ? frames[0].K.height : 0, w = cameras ? frames[0].K.width : 0;
  for (const CameraFrame& f : frames) {
    if (f.K.height != h || f.K.width != w) throw Error("observation: cameras of different sizes");
  }
  py::array_t<float> depth({cameras, h, w});
  py::array_t<std::uint8_t> segments({cameras, h, w});
  for (py::ssize_t c = 0; c < cameras; ++c) {
    std::copy(frames[c].depth_m.begin(), frames[c].depth_m.end(), depth.mutable_data() + c * h * w);
    std::copy(frames[c].segments.begin(), frames[c].segments.end(), segments.mutable_data() + c * h * w);
  }
  py::array_t<std::uint8_t> cloud_segments(static_cast<py::ssize_t>(cloud.size()));
  std::copy(cloud.segments.begin(), cloud.segments.end(), cloud_segments.mutable_data());
  const Pose& p = observation.robot.pose;
  d["depth"] = depth;
  d["segments"] = segments;
  d["cloud"] = cloud_array(cloud);
  d["cloud_segments"] = cloud_segments;
  d["pose"] = py::array_t<double>(4, std::array<double, 4>{p.x, p.y, p.z, p.yaw}.data());
  d["opening"] = observation.robot.opening;
  d["holding"] = observation.robot.holding;
  d["image"] = image_array(image);
  return d;
}

}  // namespace seil::python
