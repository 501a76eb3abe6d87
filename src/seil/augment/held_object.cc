#include "seil/augment/held_object.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "seil/core/gripper_geometry.h"

namespace seil::augment {
namespace {

constexpr std::int64_t kAxis = std::int64_t{1} << 20;  // voxel indices fit in 21 bits each

// Clamped, so that a far-off point (kilometres) shares an edge voxel instead of overflowing.
std::int64_t cell(float v) {
  const double index = std::clamp(std::floor(static_cast<double>(v) / kHeldVoxel_m), -double(kAxis), double(kAxis - 1));
  return static_cast<std::int64_t>(index) + kAxis;
}
std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
  const auto field = [](std::int64_t v) { return static_cast<std::uint64_t>(v) & (2 * kAxis - 1); };
  return static_cast<std::int64_t>((field(i) << 42) | (field(j) << 21) | field(k));
}
std::int64_t voxel_of(const Eigen::Vector3f& p) { return key(cell(p.x()), cell(p.y()), cell(p.z())); }

// The point relative to the gripper in its frame G (offset turned by -yaw).
Eigen::Vector3d in_gripper(const Eigen::Vector3f& p, const Pose& g) {
  const double c = std::cos(g.yaw), s = std::sin(g.yaw);
  const double dx = p.x() - g.x, dy = p.y() - g.y;
  return {c * dx + s * dy, -s * dx + c * dy, p.z() - g.z};
}

// Where a held point goes when the gripper moves from `from` to `to`.
Eigen::Vector3f carried_point(const Eigen::Vector3f& q, const Pose& from, const Pose& to) {
  const Eigen::Vector3d p_G = in_gripper(q, from);
  const double c = std::cos(to.yaw), s = std::sin(to.yaw);
  return {static_cast<float>(to.x + c * p_G.x() - s * p_G.y()), static_cast<float>(to.y + s * p_G.x() + c * p_G.y()),
          static_cast<float>(to.z + p_G.z())};
}

bool between_fingers(const Eigen::Vector3d& p_G, double opening) {
  const double gap_half = std::clamp(opening, 0.0, 1.0) * GripperGeometry::kMaxFingerTravel_m;
  return std::abs(p_G.x()) < gap_half && std::abs(p_G.y()) <= GripperGeometry::kPadHalfWidth_m &&
         p_G.z() >= -kHeldVoxel_m && p_G.z() <= 2 * GripperGeometry::kPadHalfLength_m;
}

}  // namespace

HeldObject split_held_object(const PointCloud& cloud, const RobotState& robot) {
  HeldObject out;
  out.grip = robot.pose;
  const Pose& g = robot.pose;
  const double top = g.z + 2 * GripperGeometry::kPadHalfLength_m + kHeldVoxel_m;
  // The points a held set could reach, by voxel; BFS over occupied neighbours from the
  // voxels between the fingers.
  std::unordered_map<std::int64_t, std::vector<int>> voxels;
  std::vector<std::int64_t> frontier;
  std::unordered_set<std::int64_t> reached;
  const double near = kHeldMaxReach_m + 2 * kHeldVoxel_m;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.p_W[i];
    if (!(std::abs(p.x() - g.x) <= near && std::abs(p.y() - g.y) <= near && p.z() <= top &&
          p.z() >= g.z - kHeldMaxHang_m - 2 * kHeldVoxel_m)) {
      continue;
    }
    const std::int64_t v = voxel_of(p);
    voxels[v].push_back(static_cast<int>(i));
    if (between_fingers(in_gripper(p, g), robot.opening) && reached.insert(v).second) frontier.push_back(v);
  }
  // Nothing between the fingers is nothing to carry; a set that reaches too far is attached.
  bool separable = !frontier.empty();
  while (!frontier.empty() && separable) {
    const std::int64_t v = frontier.back();
    frontier.pop_back();
    for (int i : voxels[v]) {
      const Eigen::Vector3f& p = cloud.p_W[i];
      if (std::hypot(p.x() - g.x, p.y() - g.y) > kHeldMaxReach_m || p.z() < g.z - kHeldMaxHang_m) separable = false;
    }
    const std::int64_t i = v >> 42, j = (v >> 21) & (2 * kAxis - 1), k = v & (2 * kAxis - 1);  // v >= 0
    for (std::int64_t di = -1; di <= 1; ++di) {
      for (std::int64_t dj = -1; dj <= 1; ++dj) {
        for (std::int64_t dk = -1; dk <= 1; ++dk) {
          const std::int64_t n = key(i + di, j + dj, k + dk);
          if (voxels.count(n) && reached.insert(n).second) frontier.push_back(n);
        }
      }
    }
  }
  out.separable = separable;
  if (!out.separable) {
    out.rest = cloud;
    return out;
  }
  std::vector<bool> held(cloud.size(), false);
  for (std::int64_t v : reached) {
    for (int i : voxels[v]) held[i] = true;
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PointCloud& to = held[i] ? out.held : out.rest;
    to.push_back(cloud.p_W[i], cloud.segments[i]);
    // Carried points move at most a few simulated steps (centimetres) beyond the held set.
    if (!held[i] && std::abs(cloud.p_W[i].x() - g.x) <= near + 0.1 && std::abs(cloud.p_W[i].y() - g.y) <= near + 0.1) {
      out.rest_voxels.insert(voxel_of(cloud.p_W[i]));
    }
  }
  return out;
}

PointCloud carried_to(const HeldObject& object, const Pose& to) {
  PointCloud out = object.rest;
  out.reserve(object.rest.size() + object.held.size());
  for (std::size_t i = 0; i < object.held.size(); ++i) {
    out.push_back(carried_point(object.held.p_W[i], object.grip, to), object.held.segments[i]);
  }
  return out;
}

bool carried_clear(const HeldObject& object, const Pose& to) {
  for (const Eigen::Vector3f& q : object.held.p_W) {
    if (object.rest_voxels.count(voxel_of(carried_point(q, object.grip, to)))) return false;
  }
  return true;
}

}  // namespace seil::augment
