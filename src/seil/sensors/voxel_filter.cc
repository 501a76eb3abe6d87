#include "seil/sensors/voxel_filter.h"

#include <cmath>
#include <cstdint>

namespace seil::sensors {
namespace {

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

// 21 bits per axis, offset to be non-negative: +-2.1 km at 1 mm voxels.
std::uint64_t voxel_key(const Eigen::Vector3f& p, float inverse) {
  const auto axis = [&](float v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inverse)) + (1 << 20)) & 0x1FFFFF;
  };
  return axis(p.x()) | axis(p.y()) << 21 | axis(p.z()) << 42;
}

std::uint64_t mix(std::uint64_t k) {  // splitmix64's finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

}  // namespace

void voxel_downsample(std::vector<Eigen::Vector3f>* points, double voxel_m) {
  if (points->empty()) return;
  std::size_t capacity = 1024;
  while (capacity < 2 * points->size()) capacity *= 2;
  // An open-addressing set of voxel keys, kept between calls: a robot fuses every step.
  thread_local std::vector<std::uint64_t> table;
  table.assign(capacity, kEmpty);
  const std::size_t mask = capacity - 1;
  const float inverse = static_cast<float>(1.0 / voxel_m);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points->size(); ++i) {
    const Eigen::Vector3f p = (*points)[i];
    const std::uint64_t key = voxel_key(p, inverse);
    std::size_t slot = mix(key) & mask;
    while (table[slot] != kEmpty && table[slot] != key) slot = (slot + 1) & mask;
    if (table[slot] == key) continue;
    table[slot] = key;
    (*points)[kept++] = p;
  }
  points->resize(kept);
}

}  // namespace seil::sensors
