// Strip ordering (paper Eq. 3): the heuristic against the exact DP on random strip instances, and
// the same solver on TSPLIB instances against their published optima.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>

#include "planner/tour_solver.h"
#include "tests/test_support.h"

namespace nook {
namespace {

using planner::TourProblem;

// Random strips in a 60 x 60 x 30 m box with straight Eq. 3 transitions (alpha 1, beta 3, gamma 2
// per radian of the two turns), symmetric by construction.
TourProblem RandomStripProblem(int strips, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(0, 60), z(0, 30), len(0, 15), angle(0, 2 * M_PI);
  std::vector<Eigen::Vector3d> ends = {{0, 0, 0}, {0, 0, 0}};
  std::vector<double> node_costs = {0.0};
  for (int s = 0; s < strips; ++s) {
    const Eigen::Vector3d a(xy(rng), xy(rng), z(rng));
    const double t = angle(rng), l = len(rng);
    ends.push_back(a);
    ends.push_back(a + Eigen::Vector3d(std::cos(t), std::sin(t), 0) * l);
    node_costs.push_back(l);
  }
  const int m = static_cast<int>(ends.size());
  // Direction of flight when leaving at end e (from its partner towards e); zero for the depot.
  auto out_dir = [&](int e) -> Eigen::Vector3d {
    if (e < 2) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d d = ends[e] - ends[e ^ 1];
    return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
  };
  auto turn = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (a.norm() < 0.5 || b.norm() < 0.5) return 0.0;
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  };
  std::vector<double> matrix(static_cast<size_t>(m) * m, planner::kInfeasibleCost);
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      if ((a >> 1) == (b >> 1)) continue;
      const Eigen::Vector3d d = ends[b] - ends[a];
      const Eigen::Vector3d dir = d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
      // Arriving at b means flying away from b along -out_dir(b).
      matrix[a * m + b] = d.head<2>().norm() + 3 * std::abs(d.z()) +
                          2 * (turn(out_dir(a), dir) + turn(dir, -out_dir(b)));
    }
  }
  return TourProblem::FromMatrix(m / 2, std::move(matrix), std::move(node_costs));
}

TEST(Tour, ExactDpBeatsEveryOrderOnTinyInstances) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const TourProblem problem = RandomStripProblem(4, rng);
    const planner::TourResult exact = planner::SolveTourExact(problem);
    // Brute force: all permutations of the 4 strips and 2^4 directions.
    std::vector<int> order = {1, 2, 3, 4};
    double best = 1e300;
    do {
      for (int dirs = 0; dirs < 16; ++dirs) {
        std::vector<int> entries = {0};
        for (int k = 0; k < 4; ++k) entries.push_back(2 * order[k] + ((dirs >> k) & 1));
        best = std::min(best, planner::TourCost(problem, entries));
      }
    } while (std::next_permutation(order.begin(), order.end()));
    EXPECT_NEAR(exact.cost, best, 1e-9);
    EXPECT_NEAR(planner::TourCost(problem, exact.entries), exact.cost, 1e-9);
  }
}

TEST(Tour, HeuristicWithinOnePercentOfExactOn200Instances) {
  std::mt19937_64 rng(42);
  double sum_gap = 0, max_gap = 0;
  int optimal = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int strips = 5 + trial % 8;  // 5..12
    const TourProblem problem = RandomStripProblem(strips, rng);
    const planner::TourResult exact = planner::SolveTourExact(problem);
    planner::TourOptions options;
    options.max_kicks = 1000;
    options.time_limit_s = 0.5;
    options.seed = trial + 1;
    const planner::TourResult heuristic = planner::SolveTourHeuristic(problem, options);
    ASSERT_NEAR(planner::TourCost(problem, heuristic.entries), heuristic.cost, 1e-6);
    EXPECT_LE(heuristic.lower_bound, exact.cost + 1e-6);
    const double gap = heuristic.cost / exact.cost - 1.0;
    EXPECT_GE(gap, -1e-9);
    sum_gap += gap;
    max_gap = std::max(max_gap, gap);
    optimal += gap < 1e-9;
  }
  std::cout << "heuristic vs exact on 200 instances (5-12 strips): mean gap " << 100 * sum_gap / 200
            << " %, max gap " << 100 * max_gap << " %, optimal in " << optimal << "\n";
  EXPECT_LE(sum_gap / 200, 0.01);
  EXPECT_LE(max_gap, 0.05);
}

TEST(Tour, TsplibWithinPublishedOptima) {
  NOOK_REQUIRE_SHARED_DATA();
  struct Case {
    const char* name;
    double optimum;
    double tolerance;
  };
  const Case cases[] = {{"eil51", 426, 0.01},     {"berlin52", 7542, 0.01}, {"kroA100", 21282, 0.01},
                        {"ch150", 6528, 0.01},    {"a280", 2579, 0.01},     {"pr1002", 259045, 0.03}};
  for (const Case& c : cases) {
    const auto file = testing::SharedDataDir() / "tsplib" / (std::string(c.name) + ".tsp");
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
    const planner::TsplibInstance instance = planner::ReadTsplib(file.string());
    const TourProblem problem = TourProblem::FromPoints(instance.cities, true);
    planner::TourOptions options;
    options.time_limit_s = std::clamp(0.004 * instance.cities.size(), 0.2, 3.5);
    const planner::TourResult result = planner::SolveTourHeuristic(problem, options);
    const double gap = result.cost / c.optimum - 1.0;
    std::cout << c.name << ": " << result.cost << " (optimum " << c.optimum << ", gap " << 100 * gap
              << " %, bound " << result.lower_bound << ", " << result.seconds << " s, " << result.kicks
              << " kicks)\n";
    EXPECT_LE(gap, c.tolerance) << c.name;
    EXPECT_GE(result.cost, c.optimum) << c.name;
    EXPECT_LE(result.lower_bound, c.optimum) << c.name;
    EXPECT_LE(result.seconds, 5.0) << c.name;
  }
}

TEST(Tour, NookTourCommandPrintsTheLengthLast) {
  NOOK_REQUIRE_SHARED_DATA();
  const auto nook = testing::NookBinary();
  if (nook.empty() || !std::filesystem::exists(nook)) GTEST_SKIP() << "nook binary not built";
  std::string output;
  const auto file = testing::SharedDataDir() / "tsplib" / "berlin52.tsp";
  ASSERT_EQ(testing::RunCommand(nook.string() + " tour " + file.string() + " --time-limit-s 0.5 2>/dev/null", &output), 0)
      << output;
  while (!output.empty() && output.back() == '\n') output.pop_back();
  const std::string last = output.substr(output.rfind('\n') + 1);
  ASSERT_EQ(last.rfind("length: ", 0), 0u) << last;
  EXPECT_LE(std::stod(last.substr(8)), 7542 * 1.01);
}

}  // namespace
}  // namespace nook
