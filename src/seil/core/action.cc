#include "seil/core/action.h"

#include <algorithm>

namespace seil {

Action clip_action(const Action& a, const ActionLimits& limits) {
  auto clip = [](double v, double bound) { return std::clamp(v, -bound, bound); };
  return Action{std::clamp(a.p_open, 0.0, 1.0), clip(a.dx, limits.dpos_m), clip(a.dy, limits.dpos_m),
                clip(a.dz, limits.dpos_m), clip(a.dyaw, limits.drot_rad)};
}

NormalizedAction normalize(const Action& a, const ActionLimits& limits) {
  return NormalizedAction{static_cast<float>(2.0 * a.p_open - 1.0), static_cast<float>(a.dx / limits.dpos_m),
                          static_cast<float>(a.dy / limits.dpos_m), static_cast<float>(a.dz / limits.dpos_m),
                          static_cast<float>(a.dyaw / limits.drot_rad)};
}

Action denormalize(const NormalizedAction& u, const ActionLimits& limits) {
  return Action{(u[0] + 1.0) / 2.0, u[1] * limits.dpos_m, u[2] * limits.dpos_m, u[3] * limits.dpos_m,
                u[4] * limits.drot_rad};
}

}  // namespace seil
