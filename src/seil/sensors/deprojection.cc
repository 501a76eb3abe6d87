#include "seil/sensors/deprojection.h"

#include <algorithm>
#include <cmath>

namespace seil::sensors {

Deprojector::Deprojector(const CameraCalibration& camera, const Eigen::Isometry3d& X_WB)
    : camera_(camera), X_WC_(X_WB * camera.pose_BC()), scale_(static_cast<float>(camera.depth_scale_m)) {
  const CameraIntrinsics K = camera.intrinsics();
  x_.resize(camera.width);
  y_.resize(camera.height);
  for (int col = 0; col < camera.width; ++col) x_[col] = static_cast<float>((col + 0.5 - K.cx) / K.fx);
  for (int row = 0; row < camera.height; ++row) y_[row] = static_cast<float>((row + 0.5 - K.cy) / K.fy);
  const auto units = [&](double m) { return std::clamp(m / camera.depth_scale_m, 0.0, 65535.0); };
  min_units_ = static_cast<std::uint16_t>(std::max(1.0, std::ceil(units(camera.depth_range_m[0]))));
  max_units_ = static_cast<std::uint16_t>(std::floor(units(camera.depth_range_m[1])));
}

namespace {

// Compiled for AVX-512 and AVX2 too, chosen at run time: the default x86-64 target has 4-wide
// vectors only. A free function of this file: clang wants every declaration of a function with
// clones to carry the attribute, which a member's declaration in the header would then need too.
__attribute__((target_clones("avx512f", "avx2", "default"))) void project_row(const Deprojector::RowProjection& g,
                                                                              const std::uint16_t* depth,
                                                                              const float* ray_x, int width, float* px,
                                                                              float* py, float* pz,
                                                                              std::int32_t* in_box) {
  // Locals, so that the stores cannot alias them and the loop vectorises.
  const float scale = g.scale, tx = g.t[0], ty = g.t[1], tz = g.t[2];
  const float r00 = g.r0[0], r10 = g.r0[1], r20 = g.r0[2], bx = g.base[0], by = g.base[1], bz = g.base[2];
  const float lo_x = g.lo[0], lo_y = g.lo[1], lo_z = g.lo[2], hi_x = g.hi[0], hi_y = g.hi[1], hi_z = g.hi[2];
  const std::int32_t min_units = g.min_units, max_units = g.max_units;
  for (int col = 0; col < width; ++col) {
    const std::int32_t units = depth[col];
    const float z = static_cast<float>(units) * scale;
    const float x = tx + z * (bx + r00 * ray_x[col]);
    const float y = ty + z * (by + r10 * ray_x[col]);
    const float w = tz + z * (bz + r20 * ray_x[col]);
    px[col] = x;
    py[col] = y;
    pz[col] = w;
    in_box[col] = (units >= min_units) & (units <= max_units) & (x >= lo_x) & (x <= hi_x) & (y >= lo_y) & (y <= hi_y) &
                  (w >= lo_z) & (w <= hi_z);
  }
}

}  // namespace

void Deprojector::deproject_row(const RowProjection& g, const std::uint16_t* depth, const float* ray_x, int width,
                                float* px, float* py, float* pz, std::int32_t* in_box) {
  project_row(g, depth, ray_x, width, px, py, pz, in_box);
}

Eigen::Vector3d Deprojector::p_W(int row, int col, std::uint16_t units) const {
  const double z = units * camera_.depth_scale_m;
  const CameraIntrinsics K = camera_.intrinsics();
  CameraFrame frame;
  frame.K = K;
  return X_WC_ * frame.p_C(row, col, z);
}

}  // namespace seil::sensors
