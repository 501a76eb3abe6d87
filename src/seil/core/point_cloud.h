#pragma once
// A fused point cloud in the world frame W: positions in metres plus one segment label
// per point (segment.h). This is the state the policy's observation is projected from.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "seil/core/segment.h"

namespace seil {

struct PointCloud {
  std::vector<Eigen::Vector3f> p_W;    // positions, world frame, metres
  std::vector<SegmentLabel> segments;  // one per position

  std::size_t size() const { return p_W.size(); }
  bool empty() const { return p_W.empty(); }
  void reserve(std::size_t n) {
    p_W.reserve(n);
    segments.reserve(n);
  }
  void push_back(const Eigen::Vector3f& p, SegmentLabel s) {
    p_W.push_back(p);
    segments.push_back(s);
  }
};

}  // namespace seil
