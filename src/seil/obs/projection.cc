#include "seil/obs/projection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "seil/core/error.h"
#include "seil/core/gripper_geometry.h"

namespace seil::obs {

namespace {

// Index of coordinate t = u / pixel + n / 2 when 0 <= t < n, else -1. NaN and infinities
// fail the comparison and are dropped with the points outside the square. For t >= 0,
// truncation is floor: pixel centres sit at (k + 0.5 - n/2) * pixel, symmetric about the
// gripper, so negating u maps index k to n - 1 - k exactly.
inline int index_of(double t, int n) { return (t >= 0.0 && t < n) ? static_cast<int>(t) : -1; }

}  // namespace

bool pixel_of(const ObservationConfig& config, double u_m, double v_m, int* row, int* col) {
  const double inv_pixel = 1.0 / config.pixel_m();
  const double half = 0.5 * config.size_px;
  const int r = index_of(u_m * inv_pixel + half, config.size_px);
  const int c = index_of(v_m * inv_pixel + half, config.size_px);
  if (r < 0 || c < 0) return false;
  *row = r;
  *col = c;
  return true;
}

ObservationImage project(const PointCloud& cloud, const RobotState& robot, const ObservationConfig& config) {
  const int n = config.size_px;
  if (n <= 0 || n % 2 != 0 || !(config.extent_m > 0)) {
    throw Error("observation: size_px must be a positive even number and extent_m positive");
  }
  ObservationImage image;
  image.size = n;
  image.depth_m.assign(static_cast<std::size_t>(n) * n, std::numeric_limits<float>::infinity());
  image.holding = robot.holding ? 1.0f : 0.0f;

  const Pose& g = robot.pose;
  const double crop_z = std::max(g.z - config.crop_above_tip_m, config.crop_min_m);
  const double c = config.rotate_with_yaw ? std::cos(g.yaw) : 1.0;
  const double s = config.rotate_with_yaw ? std::sin(g.yaw) : 0.0;
  const double inv_pixel = 1.0 / config.pixel_m();
  const double half = 0.5 * n;
  float* depth = image.depth_m.data();
  std::size_t kept = 0;
  for (const Eigen::Vector3f& p : cloud.p_W) {
    if (!(p.z() <= crop_z)) continue;  // also drops NaN heights
    const double dx = static_cast<double>(p.x()) - g.x;
    const double dy = static_cast<double>(p.y()) - g.y;
    // Image axes: world axes, or the gripper's (rotate by -yaw) when the image turns with it.
    const double u = config.rotate_with_yaw ? c * dx + s * dy : dx;
    const double v = config.rotate_with_yaw ? -s * dx + c * dy : dy;
    const int row = index_of(u * inv_pixel + half, n);
    const int col = index_of(v * inv_pixel + half, n);
    if (row < 0 || col < 0) continue;
    float& d = depth[static_cast<std::size_t>(row) * n + col];
    d = std::min(d, static_cast<float>(g.z - static_cast<double>(p.z())));
    ++kept;
  }
  if (kept == 0) throw Error("observation: no point of the cloud lies in the image below the gripper");

  std::vector<unsigned char> empty(image.depth_m.size());
  for (std::size_t i = 0; i < empty.size(); ++i) empty[i] = std::isinf(image.depth_m[i]) ? 1 : 0;
  fill_holes(&image.depth_m, &empty, n);
  if (config.draw_fingers) draw_fingers(&image, config, robot.opening, config.rotate_with_yaw ? 0.0 : g.yaw);
  return image;
}

void fill_holes(std::vector<float>* image, std::vector<unsigned char>* empty, int n) {
  // Exact Euclidean nearest filled pixel, ties broken by the smaller value, in two
  // separable passes: per row the nearest filled column (distance, value), then per
  // empty pixel a scan over rows outward until the row offset alone exceeds the best.
  constexpr int kNone = std::numeric_limits<int>::max();
  std::vector<int> row_dist(image->size(), kNone);
  std::vector<float> row_value(image->size(), 0.0f);
  bool any = false;
  for (int r = 0; r < n; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * n;
    int last = -1;
    for (int c = 0; c < n; ++c) {  // nearest filled at or left of c
      if (!(*empty)[base + c]) last = c;
      if (last >= 0) {
        row_dist[base + c] = c - last;
        row_value[base + c] = (*image)[base + last];
      }
    }
    int next = -1;
    for (int c = n - 1; c >= 0; --c) {  // nearest filled at or right of c
      if (!(*empty)[base + c]) next = c, any = true;
      if (next < 0) continue;
      const int d = next - c;
      const float v = (*image)[base + next];
      int& best = row_dist[base + c];
      if (d < best || (d == best && v < row_value[base + c])) {
        best = d;
        row_value[base + c] = v;
      }
    }
  }
  if (!any) throw Error("observation: hole filling needs at least one filled pixel");
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * n + c;
      if (!(*empty)[i]) continue;
      long best = std::numeric_limits<long>::max();
      float value = 0.0f;
      for (int dr = 0; dr < n && static_cast<long>(dr) * dr <= best; ++dr) {
        for (int rr : {r - dr, r + dr}) {
          if (rr < 0 || rr >= n || (dr == 0 && rr != r)) continue;
          const std::size_t j = static_cast<std::size_t>(rr) * n + c;
          if (row_dist[j] == kNone) continue;
          const long d = static_cast<long>(dr) * dr + static_cast<long>(row_dist[j]) * row_dist[j];
          if (d < best || (d == best && row_value[j] < value)) {
            best = d;
            value = row_value[j];
          }
        }
      }
      (*image)[i] = value;
    }
  }
  for (auto& e : *empty) e = 0;
}

void draw_fingers(ObservationImage* image, const ObservationConfig& config, double open_ratio, double yaw) {
  const int n = image->size;
  const double pixel = config.pixel_m();
  const double half = 0.5 * n;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d h = GripperGeometry::pad_half_size();
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d centre_G = GripperGeometry::pad_centre_G(side, std::clamp(open_ratio, 0.0, 1.0));
    // Bounding box of the rotated pad, in pixels.
    const double reach = centre_G.head<2>().norm() + h.head<2>().norm();
    const int lo = std::max(0, static_cast<int>(std::floor(half - reach / pixel)) - 1);
    const int hi = std::min(n - 1, static_cast<int>(std::ceil(half + reach / pixel)) + 1);
    for (int row = lo; row <= hi; ++row) {
      for (int col = lo; col <= hi; ++col) {
        const double u = (row + 0.5 - half) * pixel;
        const double v = (col + 0.5 - half) * pixel;
        // Pixel centre in the gripper frame G (image axes rotated by -yaw).
        const double gx = c * u + s * v;
        const double gy = -s * u + c * v;
        if (std::abs(gx - centre_G.x()) <= h.x() && std::abs(gy - centre_G.y()) <= h.y()) {
          image->at(row, col) = 0.0f;
        }
      }
    }
  }
}

}  // namespace seil::obs
