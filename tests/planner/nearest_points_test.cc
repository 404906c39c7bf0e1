// NearestPoints (planner/nearest_points.h): the grid search returns exactly the brute-force k
// nearest, on clustered, planar and far-apart point sets.
#include "planner/nearest_points.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace nook {
namespace {

std::vector<int> BruteForce(const std::vector<Eigen::Vector3d>& points, int i, int k) {
  std::vector<std::pair<double, int>> all;
  for (int j = 0; j < static_cast<int>(points.size()); ++j) {
    if (j != i) all.emplace_back((points[j] - points[i]).squaredNorm(), j);
  }
  std::sort(all.begin(), all.end());
  std::vector<int> result;
  for (int q = 0; q < std::min<int>(k, static_cast<int>(all.size())); ++q) result.push_back(all[q].second);
  return result;
}

void ExpectBruteForce(const std::vector<Eigen::Vector3d>& points, int k) {
  const std::vector<std::vector<int>> nearest = planner::NearestPoints(points, k);
  ASSERT_EQ(nearest.size(), points.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i) EXPECT_EQ(nearest[i], BruteForce(points, i, k)) << i;
}

TEST(NearestPoints, MatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> spread, planar, clusters;
  for (int i = 0; i < 600; ++i) {
    spread.emplace_back(300 * u(rng), 200 * u(rng), 40 * u(rng));
    planar.emplace_back(500 * u(rng), 80 * u(rng), 12.0);  // strips at one altitude
  }
  // Two dense clusters 2 km apart and a lone point between: the far-apart fallback.
  for (int i = 0; i < 300; ++i) clusters.emplace_back((i % 2 ? 2000.0 : 0.0) + 20 * u(rng), 20 * u(rng), 5 * u(rng));
  clusters.emplace_back(1000, 10, 3);
  ExpectBruteForce(spread, 32);
  ExpectBruteForce(planar, 32);
  ExpectBruteForce(clusters, 32);
  ExpectBruteForce(clusters, 200);  // more than one cluster holds
  ExpectBruteForce({Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)}, 32);
  EXPECT_TRUE(planner::NearestPoints({Eigen::Vector3d::Zero()}, 5)[0].empty());
}

}  // namespace
}  // namespace nook
