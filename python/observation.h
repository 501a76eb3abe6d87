#pragma once
// numpy <-> seil's observation types, for the environment and the policy bindings.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "seil/core/action.h"
#include "seil/core/episode.h"
#include "seil/core/observation_image.h"
#include "seil/core/point_cloud.h"

namespace seil::python {

namespace py = pybind11;

// A metric action from 5 numbers (p_open, dx, dy, dz, dyaw); ValueError otherwise.
Action action_of(const py::handle& action);
py::array_t<double> action_array(const Action& a);

// An N x 3 array of world-frame points (metres); the points carry no segment label.
PointCloud cloud_of(const py::array_t<float, py::array::c_style | py::array::forcecast>& cloud);
py::array_t<float> cloud_array(const PointCloud& cloud);
// pose: (x, y, z, yaw) of the fingertip centre.
RobotState robot_of(const py::handle& pose, double opening, bool holding);
// 2 x S x S float32: the depth channel and the holding plane (the network's input).
py::array_t<float> image_array(const ObservationImage& image);

// Environment.observation()'s dictionary.
py::dict observation_dict(const Observation& observation, const PointCloud& cloud, const ObservationImage& image);

}  // namespace seil::python
