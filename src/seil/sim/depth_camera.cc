#include "seil/sim/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "seil/core/error.h"

namespace seil::sim {

DepthCamera::DepthCamera(const DepthCameraConfig& config) : config_(config) {
  if (config.resolution <= 0 || config.fovy_deg <= 0 || config.fovy_deg >= 180) {
    throw Error("camera '" + config.name + "': resolution and fovy_deg must be positive (fovy below 180)");
  }
  const Eigen::Vector3d forward = (config.target_W - config.eye_W).normalized();
  const Eigen::Vector3d right = forward.cross(config.up_W).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = right;
  R_WC.col(1) = down;
  R_WC.col(2) = forward;
  X_WC_ = Eigen::Isometry3d::Identity();
  X_WC_.linear() = R_WC;
  X_WC_.translation() = config.eye_W;

  const int n = config.resolution;
  K_.width = n;
  K_.height = n;
  K_.fy = 0.5 * n / std::tan(0.5 * config.fovy_deg * M_PI / 180.0);
  K_.fx = K_.fy;
  K_.cx = 0.5 * n;
  K_.cy = 0.5 * n;

  ray_W_.resize(static_cast<std::size_t>(n) * n);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const Eigen::Vector3d ray_C((col + 0.5 - K_.cx) / K_.fx, (row + 0.5 - K_.cy) / K_.fy, 1.0);
      ray_W_[static_cast<std::size_t>(row) * n + col] = R_WC * ray_C;
    }
  }
}

CameraFrame DepthCamera::render(const mjModel* model, const mjData* data,
                                const std::vector<SegmentLabel>& geom_labels) const {
  const int n = config_.resolution;
  const std::size_t pixels = static_cast<std::size_t>(n) * n;
  CameraFrame frame;
  frame.name = config_.name;
  frame.K = K_;
  frame.X_WC = X_WC_;
  frame.depth_m.assign(pixels, 0.0f);
  frame.segments.assign(pixels, kSegmentNone);

  // Because rays have unit z-depth, the ray parameter mju_rayGeom returns is the z-depth.
  std::vector<double> best(pixels, config_.far_m);
  const Eigen::Isometry3d X_CW = X_WC_.inverse();
  const mjtNum* eye = X_WC_.translation().data();

  for (int g = 0; g < model->ngeom; ++g) {
    const SegmentLabel label = geom_labels[g];
    if (label == kSegmentNone) continue;
    const int type = model->geom_type[g];
    if (type == mjGEOM_HFIELD) {
      throw Error("depth camera: geom type of geom " + std::to_string(g) +
                  " is not supported (use primitives or meshes)");
    }
    const mjtNum* pos = data->geom_xpos + 3 * g;
    const mjtNum* mat = data->geom_xmat + 9 * g;
    const mjtNum* size = model->geom_size + 3 * g;

    // Pixel rectangle that can see the geom: project the corners of the bounding sphere's
    // cube. Planes (rbound 0, unbounded) and geoms reaching behind the camera cover all.
    int row0 = 0, row1 = n - 1, col0 = 0, col1 = n - 1;
    const double r = model->geom_rbound[g];
    if (type != mjGEOM_PLANE && r > 0) {
      const Eigen::Vector3d c_C = X_CW * Eigen::Vector3d(pos[0], pos[1], pos[2]);
      if (c_C.z() - r <= config_.near_m) {
        if (c_C.z() + r <= config_.near_m) continue;  // entirely behind the near plane
      } else {
        double u_lo = 1e30, u_hi = -1e30, v_lo = 1e30, v_hi = -1e30;
        for (int corner = 0; corner < 8; ++corner) {
          const Eigen::Vector3d q =
              c_C + r * Eigen::Vector3d(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
          const double u = K_.fx * q.x() / q.z() + K_.cx;
          const double v = K_.fy * q.y() / q.z() + K_.cy;
          u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
          v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
        }
        col0 = std::max(0, static_cast<int>(std::floor(u_lo)) - 1);
        col1 = std::min(n - 1, static_cast<int>(std::ceil(u_hi)) + 1);
        row0 = std::max(0, static_cast<int>(std::floor(v_lo)) - 1);
        row1 = std::min(n - 1, static_cast<int>(std::ceil(v_hi)) + 1);
        if (col0 > col1 || row0 > row1) continue;
      }
    }
    for (int row = row0; row <= row1; ++row) {
      for (int col = col0; col <= col1; ++col) {
        const std::size_t i = static_cast<std::size_t>(row) * n + col;
        // A mesh given by vertices alone is its convex hull, which mj_rayMesh casts against.
        const mjtNum t = type == mjGEOM_MESH ? mj_rayMesh(model, data, g, eye, ray_W_[i].data())
                                             : mju_rayGeom(pos, mat, size, eye, ray_W_[i].data(), type);
        if (t >= config_.near_m && t < best[i]) {
          best[i] = t;
          frame.segments[i] = label;
        }
      }
    }
  }
  for (std::size_t i = 0; i < pixels; ++i) {
    if (frame.segments[i] != kSegmentNone) frame.depth_m[i] = static_cast<float>(best[i]);
  }
  return frame;
}

}  // namespace seil::sim
