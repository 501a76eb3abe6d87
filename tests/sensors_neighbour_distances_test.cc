#include <gtest/gtest.h>

#include <random>

#include "seil/core/error.h"
#include "seil/sensors/neighbour_distances.h"

namespace seil {
namespace {

// The grid must give the k-d tree's answer: the same float for every point, whatever the cloud.
void expect_same_as_tree(const std::vector<Eigen::Vector3f>& points, int k, sensors::NeighbourSearchStats* stats) {
  const std::vector<float> tree = sensors::mean_neighbour_distances_by_tree(points, k, 1);
  for (int threads : {1, 2}) {
    const std::vector<float> grid = sensors::mean_neighbour_distances(points, k, threads, stats);
    ASSERT_EQ(grid.size(), points.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < points.size(); ++i) differ += std::abs(grid[i] - tree[i]) > 1e-6f * tree[i];
    EXPECT_EQ(differ, 0u) << "k " << k << ", " << threads << " threads";
  }
}

TEST(NeighbourDistances, AScannedTabletopIsAnsweredByTheGridAsTheTreeWould) {
  // A 2 mm grid table with noise, two boxes' tops and sides, and sparse flying points.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.0005f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 200; ++j) points.emplace_back(0.002f * i + noise(rng), 0.002f * j + noise(rng), noise(rng));
  }
  for (int i = 0; i < 25; ++i) {
    for (int j = 0; j < 25; ++j) {
      points.emplace_back(0.1f + 0.002f * i, 0.1f + 0.002f * j, 0.05f + noise(rng));
      points.emplace_back(0.1f + 0.002f * i, 0.1f, 0.002f * j);
    }
  }
  for (int f = 0; f < 60; ++f) points.emplace_back(0.4f * u(rng), 0.4f * u(rng), 0.2f * u(rng));
  sensors::NeighbourSearchStats stats;
  for (int k : {1, 8, 50}) expect_same_as_tree(points, k, &stats);
  // Most points have their 50 neighbours within the grid's guarantee; the flying ones do not.
  EXPECT_GT(stats.from_block, 9 * points.size() / 10);
  EXPECT_GE(stats.alone, 60u);
}

TEST(NeighbourDistances, AVolumeACollinearCloudAndDuplicatesAreAnsweredAsTheTreeWould) {
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 0.05f);
  std::vector<Eigen::Vector3f> volume;
  for (int i = 0; i < 5000; ++i) volume.emplace_back(n(rng), n(rng), n(rng));
  sensors::NeighbourSearchStats stats;
  expect_same_as_tree(volume, 10, &stats);

  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 3000; ++i) line.emplace_back(0.001f * i, 0.0f, 0.0f);
  for (int i = 0; i < 100; ++i) line.push_back(line[i * 7]);  // duplicates are neighbours at 0
  expect_same_as_tree(line, 20, &stats);
  EXPECT_FLOAT_EQ(sensors::mean_neighbour_distances(line, 1, 1)[7], 0.0f);
}

// Many equal distances: every point repeated 30 times on a 1 mm grid, so that a point's 50
// nearest are its 29 copies at 0 and copies of its neighbours, 30 at each distance. The
// selection's brackets then hold more equal values than it ranks at once.
TEST(NeighbourDistances, RepeatedPointsWithManyEqualDistancesAreAnsweredAsTheTreeWould) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      for (int copy = 0; copy < 30; ++copy) points.emplace_back(0.001f * i, 0.001f * j, 0.0f);
    }
  }
  sensors::NeighbourSearchStats stats;
  for (int k : {29, 50, 100}) expect_same_as_tree(points, k, &stats);
}

TEST(NeighbourDistances, NeedsMorePointsThanNeighbours) {
  const std::vector<Eigen::Vector3f> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(sensors::mean_neighbour_distances(three, 3, 1), Error);
  EXPECT_THROW(sensors::mean_neighbour_distances(three, 0, 1), Error);
  EXPECT_NO_THROW(sensors::mean_neighbour_distances(three, 2, 1));
}

}  // namespace
}  // namespace seil
