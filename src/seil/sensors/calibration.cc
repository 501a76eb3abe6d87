#include "seil/sensors/calibration.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "seil/core/error.h"
#include "seil/core/pose.h"
#include "seil/data/json_file.h"

namespace seil::sensors {
namespace {

void check_range(const std::vector<double>& range, const std::string& source, const std::string& field) {
  if (range.size() != 2 || !(range[0] < range[1])) {
    throw file_error(source, field, "expected [lo, hi] with lo < hi, got " + data::json_excerpt(nlohmann::json(range)));
  }
}

void check_positive(double value, const std::string& source, const std::string& field) {
  if (!(value > 0.0)) throw file_error(source, field, "must be positive, got " + std::to_string(value));
}

}  // namespace

CameraIntrinsics CameraCalibration::intrinsics() const {
  CameraIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = fx;
  K.fy = fy;
  K.cx = cx + 0.5;
  K.cy = cy + 0.5;
  return K;
}

Eigen::Isometry3d CameraCalibration::pose_BC() const {
  Eigen::Isometry3d X;
  X.matrix() = matrix_of_row_major(X_BC.data());
  return X;
}

Eigen::Isometry3d WorkspaceCalibration::X_WB() const {
  const Eigen::Vector3d centre_B(0.5 * (crop.x[0] + crop.x[1]), 0.5 * (crop.y[0] + crop.y[1]), table_height);
  const Eigen::Vector3d centre_W(0.45, 0.0, 0.0);
  return Eigen::Isometry3d(Eigen::Translation3d(centre_W - centre_B));
}

CameraSet parse_cameras(const nlohmann::json& j, const std::string& source) {
  data::check_keys(j, source, "", data::field_names<CameraSet>(), {"cameras"});
  const auto& list = j["cameras"];
  if (!list.is_array() || list.empty()) {
    throw file_error(source, "cameras", "expected a non-empty array of cameras, got " + data::json_excerpt(list));
  }
  const std::vector<std::string> known = data::field_names<CameraCalibration>();
  std::vector<std::string> required = known;
  required.erase(std::find(required.begin(), required.end(), "depth_range_m"));
  for (std::size_t i = 0; i < list.size(); ++i) {
    data::check_keys(list[i], source, "cameras/" + std::to_string(i) + "/", known, required);
  }
  CameraSet set = data::parse_fields<CameraSet>(j, source);
  std::set<std::string> names;
  for (std::size_t i = 0; i < set.cameras.size(); ++i) {
    const CameraCalibration& c = set.cameras[i];
    const std::string at = "cameras/" + std::to_string(i) + "/";
    // The name becomes a folder of the recording: keep it a plain word.
    if (c.name.empty() ||
        c.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
            std::string::npos) {
      throw file_error(source, at + "name", "expected letters, digits, '_' or '-', got \"" + c.name + "\"");
    }
    if (!names.insert(c.name).second) throw file_error(source, at + "name", "\"" + c.name + "\" appears twice");
    if (c.width <= 0 || c.width > 16384) {
      throw file_error(source, at + "width", "expected 1 to 16384 pixels, got " + std::to_string(c.width));
    }
    if (c.height <= 0 || c.height > 16384) {
      throw file_error(source, at + "height", "expected 1 to 16384 pixels, got " + std::to_string(c.height));
    }
    check_positive(c.fx, source, at + "fx");
    check_positive(c.fy, source, at + "fy");
    check_positive(c.depth_scale_m, source, at + "depth_scale_m");
    check_range(c.depth_range_m, source, at + "depth_range_m");
    if (c.X_BC.size() != 16) {
      throw file_error(source, at + "X_BC",
                       "expected 16 numbers (4 x 4, row-major), got " + std::to_string(c.X_BC.size()));
    }
    const std::string problem = rigid_transform_problem(matrix_of_row_major(c.X_BC.data()));
    if (!problem.empty()) throw file_error(source, at + "X_BC", problem);
  }
  return set;
}

CameraSet read_cameras_file(const std::string& path) {
  return parse_cameras(data::read_json_file(path, "the camera calibration"), path);
}

WorkspaceCalibration parse_workspace(const nlohmann::json& j, const std::string& source) {
  data::check_keys(j, source, "", data::field_names<WorkspaceCalibration>(), {"crop", "table_height"});
  data::check_keys(j["crop"], source, "crop/", {"x", "y", "z"}, {"x", "y", "z"});
  if (j.contains("floor")) data::check_keys(j["floor"], source, "floor/", data::field_names<FloorFill>(), {});
  if (j.contains("robot_removal")) {
    data::check_keys(j["robot_removal"], source, "robot_removal/", data::field_names<RobotRemovalSettings>(), {});
  }
  if (j.contains("outliers"))
    data::check_keys(j["outliers"], source, "outliers/", data::field_names<OutlierSettings>(), {});
  const WorkspaceCalibration w = data::parse_fields<WorkspaceCalibration>(j, source);
  check_range(w.crop.x, source, "crop/x");
  check_range(w.crop.y, source, "crop/y");
  check_range(w.crop.z, source, "crop/z");
  if (!(w.voxel_m >= 0.0))
    throw file_error(source, "voxel_m", "must be 0 or positive, got " + std::to_string(w.voxel_m));
  check_positive(w.floor.spacing_m, source, "floor/spacing_m");
  if (!(w.floor.margin_m >= 0.0)) {
    throw file_error(source, "floor/margin_m", "must be 0 or positive, got " + std::to_string(w.floor.margin_m));
  }
  if (w.outliers.neighbours < 0 || w.outliers.neighbours > 1000) {
    throw file_error(source, "outliers/neighbours",
                     "expected 0 (no outlier removal) to 1000, got " + std::to_string(w.outliers.neighbours));
  }
  check_positive(w.outliers.std_ratio, source, "outliers/std_ratio");
  if (!(w.robot_removal.margin_m >= 0.0)) {
    throw file_error(source, "robot_removal/margin_m",
                     "must be 0 or positive, got " + std::to_string(w.robot_removal.margin_m));
  }
  return w;
}

WorkspaceCalibration read_workspace_file(const std::string& path) {
  return parse_workspace(data::read_json_file(path, "the workspace"), path);
}

}  // namespace seil::sensors
