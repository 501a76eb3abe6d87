#include "seil/augment/gripper_collision.h"

#include <algorithm>
#include <cmath>

#include "seil/core/gripper_geometry.h"

namespace seil::augment {

PointCloud points_near(const PointCloud& cloud, const Eigen::Vector3d& centre_W, double radius_m, double max_z_m) {
  PointCloud near;
  const float cx = static_cast<float>(centre_W.x()), cy = static_cast<float>(centre_W.y());
  const float r = static_cast<float>(radius_m), top = static_cast<float>(max_z_m);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.p_W[i];
    if (std::abs(p.x() - cx) <= r && std::abs(p.y() - cy) <= r && p.z() <= top) near.push_back(p, cloud.segments[i]);
  }
  return near;
}

int gripper_collisions(const PointCloud& cloud, const Pose& pose, double open_ratio) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  struct Box {
    Eigen::Vector3d centre, half;
  };
  const double opening = std::clamp(open_ratio, 0.0, 1.0);
  const Box boxes[3] = {{GripperGeometry::pad_centre_G(0, opening), GripperGeometry::pad_half_size()},
                        {GripperGeometry::pad_centre_G(1, opening), GripperGeometry::pad_half_size()},
                        {GripperGeometry::palm_centre_G(), GripperGeometry::palm_half_size()}};
  int hits = 0;
  for (const Eigen::Vector3f& p : cloud.p_W) {
    // The point in the gripper frame G: rotate the offset by -yaw.
    const double dx = p.x() - pose.x, dy = p.y() - pose.y, dz = p.z() - pose.z;
    const Eigen::Vector3d p_G(c * dx + s * dy, -s * dx + c * dy, dz);
    for (const Box& b : boxes) {
      if (((p_G - b.centre).cwiseAbs() - b.half).maxCoeff() < 0.0) {
        ++hits;
        break;
      }
    }
  }
  return hits;
}

}  // namespace seil::augment
