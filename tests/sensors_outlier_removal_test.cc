#include <gtest/gtest.h>

#include <random>

#include "seil/sensors/outlier_removal.h"

namespace seil {
namespace {

TEST(OutlierRemoval, RemovesPlantedOutliersAndKeepsTheSurface) {
  // A 1 mm grid of 100 x 100 points on a plane, and 20 points floating 5-10 cm above it.
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) points.emplace_back(0.001f * i, 0.001f * j, 0.0f);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> outliers;
  for (int k = 0; k < 20; ++k) outliers.emplace_back(0.1f * u(rng), 0.1f * u(rng), 0.05f + 0.05f * u(rng));
  // Interleaved, so that the kept order is checked too.
  std::vector<Eigen::Vector3f> cloud;
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.push_back(points[i]);
    if (i % 500 == 0 && i / 500 < outliers.size()) cloud.push_back(outliers[i / 500]);
  }
  const sensors::OutlierRemovalStats stats = sensors::remove_statistical_outliers(&cloud, 20, 2.0);
  EXPECT_EQ(stats.removed, 20u);
  EXPECT_EQ(cloud, points);  // every surface point kept, in order
  // Interior grid points' 20 nearest neighbours: 4 at 1 mm, 4 at 1.41 mm, 4 at 2 mm, 8 at 2.24 mm.
  EXPECT_GT(stats.mean_m, 0.0017);
  EXPECT_LT(stats.threshold_m, 0.01);
}

TEST(OutlierRemoval, ZeroNeighboursOrATinyCloudIsLeftAlone) {
  std::vector<Eigen::Vector3f> cloud = {{0, 0, 0}, {1, 1, 1}, {0, 0, 0.001f}};
  EXPECT_EQ(sensors::remove_statistical_outliers(&cloud, 0, 2.0).removed, 0u);
  EXPECT_EQ(sensors::remove_statistical_outliers(&cloud, 5, 2.0).removed, 0u);
  EXPECT_EQ(cloud.size(), 3u);
}

TEST(OutlierRemoval, OneAndTwoThreadsAgree) {
  std::vector<Eigen::Vector3f> a;
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 0.05f);
  for (int i = 0; i < 20000; ++i) a.emplace_back(n(rng), n(rng), n(rng));
  std::vector<Eigen::Vector3f> b = a;
  sensors::remove_statistical_outliers(&a, 10, 1.0, 1);
  sensors::remove_statistical_outliers(&b, 10, 1.0, 2);
  EXPECT_EQ(a, b);
  EXPECT_LT(a.size(), 20000u);
}

}  // namespace
}  // namespace seil
