#include <gtest/gtest.h>

#include "seil/sensors/voxel_filter.h"

namespace seil {
namespace {

TEST(VoxelFilter, KeepsTheFirstPointOfEachVoxelInOrder) {
  std::vector<Eigen::Vector3f> points = {{0.0005f, 0.0005f, 0.0f}, {0.0015f, 0.0f, 0.0f},    {0.0009f, 0.0001f, 0.0f},
                                         {-0.0005f, 0.0f, 0.0f},   {0.0015f, 0.0019f, 0.0f}, {0.0f, 0.0f, 0.0025f}};
  sensors::voxel_downsample(&points, 0.002);
  // Voxels of 2 mm: the first three share [0, 2 mm)^2 x [0, 2 mm); -0.5 mm is the next one down;
  // (1.5, 1.9, 0) shares the first; z = 2.5 mm is the voxel above.
  const std::vector<Eigen::Vector3f> want = {{0.0005f, 0.0005f, 0.0f}, {-0.0005f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0025f}};
  EXPECT_EQ(points, want);
}

TEST(VoxelFilter, ADenseGridBecomesOnePointPerVoxel) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 200; ++j) points.emplace_back(0.0005f * i + 0.0001f, 0.0005f * j + 0.0001f, 0.0001f);
  }
  sensors::voxel_downsample(&points, 0.002);
  EXPECT_EQ(points.size(), 50u * 50u);  // 0.1 m square in 2 mm voxels
}

}  // namespace
}  // namespace seil
