#pragma once
// A calibrated camera's depth image -> points in the world frame W. The per-pixel ray
// directions are computed once per camera, so a step costs one multiply-add per coordinate.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "seil/core/depth_image.h"
#include "seil/sensors/calibration.h"

namespace seil::sensors {

class Deprojector {
 public:
  // X_WB: seil's world frame in the base frame's terms (WorkspaceCalibration::X_WB).
  Deprojector(const CameraCalibration& camera, const Eigen::Isometry3d& X_WB);

  const CameraCalibration& camera() const { return camera_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }

  // The point pixel (row, col) sees at `units` of depth (the camera's depth scale), in W.
  Eigen::Vector3d p_W(int row, int col, std::uint16_t units) const;

  // Appends to `out` every pixel's point whose depth is a return within the camera's range
  // (not 0, not beyond), that lies in the box [lo, hi] and for which keep(p_W) holds, row by row
  // over [row_begin, row_end) (row_end < 0: to the last). `image` must have the camera's size.
  template <class Keep>
  void deproject(const DepthImage& image, const Eigen::Array3f& lo, const Eigen::Array3f& hi, Keep&& keep,
                 std::vector<Eigen::Vector3f>* out, int row_begin = 0, int row_end = -1) const {
    const Eigen::Matrix3f R = X_WC_.rotation().cast<float>();
    const Eigen::Vector3f t = X_WC_.translation().cast<float>();
    if (row_end < 0) row_end = camera_.height;
    const int width = camera_.width;
    thread_local std::vector<float> row_points;
    thread_local std::vector<std::int32_t> row_in_box;
    row_points.resize(3 * static_cast<std::size_t>(width));
    row_in_box.resize(width);
    float* const px = row_points.data();
    float* const py = px + width;
    float* const pz = py + width;
    std::int32_t* const in_box = row_in_box.data();
    RowProjection geometry;
    geometry.scale = scale_;
    geometry.t = {t.x(), t.y(), t.z()};
    geometry.r0 = {R(0, 0), R(1, 0), R(2, 0)};
    geometry.lo = {lo.x(), lo.y(), lo.z()};
    geometry.hi = {hi.x(), hi.y(), hi.z()};
    geometry.min_units = min_units_;
    geometry.max_units = max_units_;
    for (int row = row_begin; row < row_end; ++row) {
      const std::uint16_t* depth = image.units.data() + static_cast<std::size_t>(row) * width;
      // Each row's rays lie in one plane: p_W = t + z * (R * ray) with ray = (x[col], y[row], 1).
      const Eigen::Vector3f base = R.col(1) * y_[row] + R.col(2);
      geometry.base = {base.x(), base.y(), base.z()};
      // Every pixel of the row at once (vectorised), then the few in the box one by one.
      deproject_row(geometry, depth, x_.data(), width, px, py, pz, in_box);
      for (int col = 0; col < width; ++col) {
        if (!in_box[col]) continue;
        const Eigen::Vector3f p(px[col], py[col], pz[col]);
        if (keep(p)) out->push_back(p);
      }
    }
  }

  // The same without a box.
  template <class Keep>
  void deproject(const DepthImage& image, Keep&& keep, std::vector<Eigen::Vector3f>* out) const {
    const Eigen::Array3f everywhere = Eigen::Array3f::Constant(std::numeric_limits<float>::infinity());
    deproject(image, -everywhere, everywhere, keep, out);
  }

  // What one row's deprojection needs, by value.
  struct RowProjection {
    float scale;
    std::array<float, 3> t, r0, base, lo, hi;  // r0: R's first column; base: the row's R (0, y, 1)
    std::int32_t min_units, max_units;
  };

 private:
  // p[col] for every column, and in_box[col]: whether its depth is a return and p lies in the box.
  static void deproject_row(const RowProjection& g, const std::uint16_t* depth, const float* ray_x, int width,
                            float* px, float* py, float* pz, std::int32_t* in_box);

  CameraCalibration camera_;
  Eigen::Isometry3d X_WC_;
  std::vector<float> x_, y_;  // per column / row: the ray's x / y at unit depth
  float scale_;
  std::uint16_t min_units_, max_units_;  // the range, in depth units; min_units_ >= 1
};

}  // namespace seil::sensors
