#pragma once
// Per-pixel / per-point segment labels. A depth camera labels every pixel with what it
// hit; the robot is removed from the state by dropping the kGripper label (segmentation,
// not a height crop).
#include <cstdint>

namespace seil {

using SegmentLabel = std::uint8_t;

inline constexpr SegmentLabel kSegmentNone = 0;      // no return (beyond the far plane)
inline constexpr SegmentLabel kSegmentTable = 1;     // table / floor
inline constexpr SegmentLabel kSegmentGripper = 2;   // the robot's own geometry
inline constexpr SegmentLabel kSegmentObject0 = 10;  // task object i is kSegmentObject0 + i
// A real camera's point: no segmentation exists, the robot was removed by geometry
// (sensors/robot_removal.h).
inline constexpr SegmentLabel kSegmentUnlabelled = 255;

}  // namespace seil
