#include "seil/sensors/sensor_fusion.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "seil/core/error.h"
#include "seil/sensors/floor_fill.h"
#include "seil/sensors/outlier_removal.h"
#include "seil/sensors/robot_removal.h"
#include "seil/sensors/voxel_filter.h"

namespace seil::sensors {

SensorFusion::SensorFusion(const CameraSet& cameras, const WorkspaceCalibration& workspace)
    : cameras_(cameras), workspace_(workspace), X_WB_(workspace.X_WB()) {
  crop_lo_W_ = (X_WB_ * workspace.crop_lo_B()).cast<float>();
  crop_hi_W_ = (X_WB_ * workspace.crop_hi_B()).cast<float>();
  for (const CameraCalibration& camera : cameras.cameras) deprojectors_.emplace_back(camera, X_WB_);
  floor_ = floor_points(workspace.floor, crop_lo_W_.head<2>().cast<double>(), crop_hi_W_.head<2>().cast<double>());
}

RobotState SensorFusion::to_world(const RobotState& robot_B) const {
  RobotState robot = robot_B;
  const Eigen::Vector3d p_W = X_WB_ * robot_B.pose.position();
  robot.pose.x = p_W.x();
  robot.pose.y = p_W.y();
  robot.pose.z = p_W.z();
  return robot;
}

void SensorFusion::select_points(const std::vector<DepthImage>& images, const RobotState& robot_W,
                                 std::vector<Eigen::Vector3f>* points) const {
  if (images.size() != deprojectors_.size()) {
    throw Error("sensor fusion: " + std::to_string(images.size()) + " depth images for " +
                std::to_string(deprojectors_.size()) + " cameras");
  }
  const RobotMask robot(workspace_.robot_removal, robot_W);
  const Eigen::Array3f lo = crop_lo_W_.array(), hi = crop_hi_W_.array();
  const auto keep = [&robot](const Eigen::Vector3f& p) { return !robot.removes(p); };
  int total_rows = 0;
  for (std::size_t c = 0; c < images.size(); ++c) {
    const CameraCalibration& camera = cameras_.cameras[c];
    if (images[c].width != camera.width || images[c].height != camera.height ||
        images[c].units.size() != static_cast<std::size_t>(camera.width) * camera.height) {
      throw Error("sensor fusion: camera " + camera.name + ": a " + std::to_string(images[c].width) + "x" +
                  std::to_string(images[c].height) + " image, but its calibration is " + std::to_string(camera.width) +
                  "x" + std::to_string(camera.height));
    }
    total_rows += camera.height;
  }
  // The cameras' rows, one after another, in two halves on two threads; the second half's points
  // follow the first's, so the order is the one a single pass gives.
  const auto rows = [&](int begin, int end, std::vector<Eigen::Vector3f>* out) {
    int first = 0;  // the global index of camera c's first row
    for (std::size_t c = 0; c < images.size(); ++c) {
      const int height = cameras_.cameras[c].height;
      const int b = std::max(begin - first, 0), e = std::min(end - first, height);
      if (b < e) deprojectors_[c].deproject(images[c], lo, hi, keep, out, b, e);
      first += height;
    }
  };
  const int half = total_rows / 2;
  thread_local std::vector<Eigen::Vector3f> second;
  second.clear();
  std::thread other(rows, half, total_rows, &second);
  rows(0, half, points);
  other.join();
  points->insert(points->end(), second.begin(), second.end());
}

PointCloud SensorFusion::fuse(const std::vector<DepthImage>& images, const RobotState& robot_W,
                              FusionTimings* timings) const {
  FusionTimings t;
  auto last = std::chrono::steady_clock::now();
  const auto lap_ms = [&last] {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    return ms;
  };
  thread_local std::vector<Eigen::Vector3f> points;
  points.clear();
  select_points(images, robot_W, &points);
  t.deprojected = points.size();
  t.deproject_ms = lap_ms();
  if (workspace_.voxel_m > 0.0) voxel_downsample(&points, workspace_.voxel_m);
  t.voxels = points.size();
  t.voxel_ms = lap_ms();
  t.removed_outliers =
      remove_statistical_outliers(&points, workspace_.outliers.neighbours, workspace_.outliers.std_ratio).removed;
  t.outliers_ms = lap_ms();

  PointCloud cloud;
  cloud.reserve(points.size() + floor_.size());
  cloud.p_W.assign(points.begin(), points.end());
  cloud.segments.assign(points.size(), kSegmentUnlabelled);
  cloud.p_W.insert(cloud.p_W.end(), floor_.begin(), floor_.end());
  cloud.segments.resize(cloud.p_W.size(), kSegmentTable);
  t.floor_ms = lap_ms();
  if (timings != nullptr) *timings = t;
  return cloud;
}

}  // namespace seil::sensors
