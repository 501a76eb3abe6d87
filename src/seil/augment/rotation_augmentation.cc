#include "seil/augment/rotation_augmentation.h"

#include <algorithm>
#include <cmath>

#include "seil/core/d4.h"
#include "seil/core/rng.h"

namespace seil::augment {

const std::vector<EnumName<OutOfBoxRule>>& enum_names(OutOfBoxRule) {
  static const std::vector<EnumName<OutOfBoxRule>> names = {{OutOfBoxRule::kScale, "scale"},
                                                            {OutOfBoxRule::kClip, "clip"}};
  return names;
}

double sample_angle(std::uint64_t sample_seed, int k) {
  Rng rng(derive_seed(sample_seed, static_cast<std::uint64_t>(k)));
  return rng.uniform(0.0, 2.0 * M_PI);
}

int quarter_turns(double theta) {
  const double q = theta / (M_PI / 2);
  const double k = std::round(q);
  if (std::abs(theta - k * (M_PI / 2)) > 1e-12) return -1;
  return static_cast<int>(((static_cast<long>(k) % 4) + 4) % 4);
}

NormalizedAction rotate_action(const NormalizedAction& a, double theta, OutOfBoxRule rule, bool* left_box) {
  NormalizedAction out = a;
  const int k = quarter_turns(theta);
  if (k >= 0) {
    const auto [x, y] = D4Element{k, false}.apply(a[1], a[2]);
    out[1] = static_cast<float>(x), out[2] = static_cast<float>(y);
    if (left_box) *left_box = false;
    return out;
  }
  const double c = std::cos(theta), s = std::sin(theta);
  double x = c * a[1] - s * a[2];
  double y = s * a[1] + c * a[2];
  const double extent = std::max(std::abs(x), std::abs(y));
  if (left_box) *left_box = extent > 1.0;
  if (extent > 1.0) {
    if (rule == OutOfBoxRule::kScale) {
      x /= extent, y /= extent;
    } else {
      x = std::clamp(x, -1.0, 1.0), y = std::clamp(y, -1.0, 1.0);
    }
  }
  out[1] = static_cast<float>(x), out[2] = static_cast<float>(y);
  return out;
}

ObservationImage rotate_image(const ObservationImage& image, double theta) {
  ObservationImage out{image.size, std::vector<float>(image.depth_m.size()), image.holding};
  rotate_image_into(image, theta, out.depth_m.data());
  return out;
}

void rotate_image_into(const ObservationImage& image, double theta, float* out) {
  const int n = image.size;
  const int k = quarter_turns(theta);
  if (k >= 0) {
    const std::vector<float> turned = D4Element{k, false}.apply_image(image.depth_m, n);
    std::copy(turned.begin(), turned.end(), out);
    return;
  }
  const double c = std::cos(theta), s = std::sin(theta);
  const double half = 0.5 * n;
  const float* in = image.depth_m.data();
  for (int r = 0; r < n; ++r) {
    // The source of output position q = (u, v) is R(-theta) q; along a row v grows by 1,
    // so the source moves by (s, c) per pixel. Sources beyond the edge take the edge.
    const double u = r + 0.5 - half, v0 = 0.5 - half;
    double fr = c * u + s * v0 + half - 0.5;
    double fc = -s * u + c * v0 + half - 0.5;
    float* row = out + static_cast<std::size_t>(r) * n;
    for (int col = 0; col < n; ++col, fr += s, fc += c) {
      const double cr = std::clamp(fr, 0.0, n - 1.0), cc = std::clamp(fc, 0.0, n - 1.0);
      const int r0 = std::min(static_cast<int>(cr), n - 2), c0 = std::min(static_cast<int>(cc), n - 2);
      const float wr = static_cast<float>(cr - r0), wc = static_cast<float>(cc - c0);
      const float* p = in + static_cast<std::size_t>(r0) * n + c0;
      const float top = p[0] + wc * (p[1] - p[0]);
      const float bottom = p[n] + wc * (p[n + 1] - p[n]);
      row[col] = top + wr * (bottom - top);
    }
  }
}

}  // namespace seil::augment
