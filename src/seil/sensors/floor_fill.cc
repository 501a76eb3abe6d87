#include "seil/sensors/floor_fill.h"

#include <cmath>

namespace seil::sensors {

std::vector<Eigen::Vector3f> floor_points(const FloorFill& floor, const Eigen::Vector2d& lo_W,
                                          const Eigen::Vector2d& hi_W) {
  std::vector<Eigen::Vector3f> points;
  if (!floor.enabled || floor.margin_m <= 0.0) return points;
  const Eigen::Vector2d lo = lo_W.array() - floor.margin_m, hi = hi_W.array() + floor.margin_m;
  const double s = floor.spacing_m;
  // The far edge is a grid line too when the extent is a whole number of spacings; the crop
  // corners arrive as floats, so a thousandth of a spacing keeps rounding from dropping it.
  const long nx = static_cast<long>(std::floor((hi.x() - lo.x()) / s + 1e-3)) + 1;
  const long ny = static_cast<long>(std::floor((hi.y() - lo.y()) / s + 1e-3)) + 1;
  const float z = static_cast<float>(-floor.below_table_m);
  for (long i = 0; i < nx; ++i) {
    const double x = lo.x() + i * s;
    const double e = 1e-3 * s;  // a grid line on the crop's edge is the table's
    const bool inside_x = x >= lo_W.x() - e && x <= hi_W.x() + e;
    for (long j = 0; j < ny; ++j) {
      const double y = lo.y() + j * s;
      if (inside_x && y >= lo_W.y() - e && y <= hi_W.y() + e) continue;  // the table is seen there
      points.emplace_back(static_cast<float>(x), static_cast<float>(y), z);
    }
  }
  return points;
}

}  // namespace seil::sensors
