#include "seil/sensors/synthetic_scene.h"

#include <cmath>
#include <limits>
#include <random>

namespace seil::sensors {
namespace {

// The ray's entry distance into the box (slab method), or infinity.
double hit_box(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / dir[a];
    double t0 = (box.min()[a] - origin[a]) * inv, t1 = (box.max()[a] - origin[a]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return std::numeric_limits<double>::infinity();
  }
  return lo;
}

}  // namespace

CameraCalibration look_at_camera(const std::string& name, int width, int height, double fovy_deg,
                                 const Eigen::Vector3d& eye_B, const Eigen::Vector3d& target_B, double depth_scale_m) {
  CameraCalibration c;
  c.name = name;
  c.width = width;
  c.height = height;
  c.fy = c.fx = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  c.cx = 0.5 * width - 0.5;
  c.cy = 0.5 * height - 0.5;
  c.depth_scale_m = depth_scale_m;
  const Eigen::Vector3d z = (target_B - eye_B).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.block<3, 1>(0, 0) = x;
  X.block<3, 1>(0, 1) = y;
  X.block<3, 1>(0, 2) = z;
  X.block<3, 1>(0, 3) = eye_B;
  c.X_BC.resize(16);
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) c.X_BC[4 * r + k] = X(r, k);
  }
  return c;
}

DepthImage render_depth(const SyntheticScene& scene, const Deprojector& camera) {
  const CameraCalibration& c = camera.camera();
  DepthImage image{c.width, c.height, std::vector<std::uint16_t>(static_cast<std::size_t>(c.width) * c.height, 0)};
  std::mt19937_64 rng(scene.seed);
  std::normal_distribution<double> noise(0.0, scene.noise_std_m > 0.0 ? scene.noise_std_m : 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d origin = camera.X_WC().translation();
  const Eigen::Matrix3d R = camera.X_WC().rotation();
  const CameraIntrinsics K = c.intrinsics();
  const double range_lo = c.depth_range_m[0], range_hi = c.depth_range_m[1];
  for (int row = 0; row < c.height; ++row) {
    for (int col = 0; col < c.width; ++col) {
      // The ray at unit z-depth, so the distance along it is the z-depth itself.
      const Eigen::Vector3d ray_C((col + 0.5 - K.cx) / K.fx, (row + 0.5 - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d dir = R * ray_C;
      double z = std::numeric_limits<double>::infinity();
      if (dir.z() < 0.0) z = (scene.table_z_W - origin.z()) / dir.z();
      for (const auto& box : scene.boxes) z = std::min(z, hit_box(box, origin, dir));
      if (scene.flying_pixels > 0.0 && uniform(rng) < scene.flying_pixels)
        z = range_lo + uniform(rng) * (range_hi - range_lo);
      if (!std::isfinite(z)) continue;
      if (scene.noise_std_m > 0.0) z += noise(rng);
      if (z < range_lo || z > range_hi) continue;
      image.units[static_cast<std::size_t>(row) * c.width + col] =
          static_cast<std::uint16_t>(std::lround(std::min(z / c.depth_scale_m, 65535.0)));
    }
  }
  return image;
}

}  // namespace seil::sensors
