#pragma once
// The dihedral group D4 (rotations by multiples of 90 degrees about +z, and reflections)
// acting on the world about the gripper, on (dx, dy), on yaw, and on square images in
// the observation layout (rows along +x, columns along +y). These are the exact
// symmetries the projection and the equivariant networks are tested against.
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

namespace seil {

struct D4Element {
  int rotations = 0;     // k: rotate by k * 90 degrees counter-clockwise (seen from above)
  bool reflect = false;  // first mirror y -> -y (the column flip), then rotate

  static std::vector<D4Element> all() {
    std::vector<D4Element> g;
    for (int m = 0; m < 2; ++m)
      for (int k = 0; k < 4; ++k) g.push_back({k, m == 1});
    return g;
  }

  // (x, y) relative to the pivot -> g (x, y). Exact: only negations and swaps.
  std::pair<double, double> apply(double x, double y) const {
    if (reflect) y = -y;
    for (int i = 0; i < rotations; ++i) std::tie(x, y) = std::make_pair(-y, x);
    return {x, y};
  }
  double apply_yaw(double yaw) const { return (reflect ? -yaw : yaw) + rotations * (M_PI / 2); }
  // Sign of the dyaw component (the sign representation: -1 under reflections).
  double yaw_sign() const { return reflect ? -1.0 : 1.0; }

  // out = g . image for a square, row-major image of side n: out[g(r, c)] = in[r, c].
  template <typename T>
  std::vector<T> apply_image(const std::vector<T>& in, int n) const {
    std::vector<T> out(in.size());
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        int rr = r, cc = reflect ? n - 1 - c : c;
        // A 90-degree turn of the world moves pixel (r, c) to (n - 1 - c, r).
        for (int i = 0; i < rotations; ++i) std::tie(rr, cc) = std::make_pair(n - 1 - cc, rr);
        out[static_cast<std::size_t>(rr) * n + cc] = in[static_cast<std::size_t>(r) * n + c];
      }
    }
    return out;
  }
};

}  // namespace seil
