// Strip-ordering solver on TSPLIB (cities = strips of length 0, EUC_2D rounding): length against
// the published optimum, the Held-Karp lower bound and the time, in one table; and the heuristic
// against the exact DP on random strip instances.
//   bench_tour [TSPLIB_DIR] [--time-limit-s S]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "planner/tour_solver.h"

namespace {

struct Instance {
  const char* name;
  double optimum;
};

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = NOOK_BENCH_TSPLIB_DIR;
  double time_limit = -1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--time-limit-s") && i + 1 < argc) time_limit = std::atof(argv[++i]);
    else dir = argv[i];
  }
  const Instance instances[] = {{"eil51", 426},     {"berlin52", 7542}, {"st70", 675},     {"eil76", 538},
                                {"pr76", 108159},   {"kroA100", 21282}, {"ch150", 6528},   {"a280", 2579},
                                {"lin318", 42029},  {"pcb442", 50778},  {"rat783", 8806},  {"pr1002", 259045}};
  std::printf("| instance | n | optimum | nook | gap %% | lower bound | bound gap %% | time s | kicks |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const Instance& instance : instances) {
    const auto file = dir / (std::string(instance.name) + ".tsp");
    if (!std::filesystem::exists(file)) continue;
    const nook::planner::TsplibInstance tsp = nook::planner::ReadTsplib(file.string());
    const int n = static_cast<int>(tsp.cities.size());
    nook::planner::TourOptions options;
    options.time_limit_s = time_limit > 0 ? time_limit : std::clamp(0.004 * n, 0.2, 3.5);
    const auto problem = nook::planner::TourProblem::FromPoints(tsp.cities, true);
    const auto result = nook::planner::SolveTourHeuristic(problem, options);
    std::printf("| %s | %d | %.0f | %.0f | %.2f | %.0f | %.2f | %.2f | %lld |\n", instance.name, n, instance.optimum,
                result.cost, 100 * (result.cost / instance.optimum - 1), result.lower_bound,
                100 * (1 - result.lower_bound / instance.optimum), result.seconds,
                static_cast<long long>(result.kicks));
    std::fflush(stdout);
  }
  // Random strip instances: heuristic vs exact DP.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0, 60), len(0, 15), angle(0, 2 * M_PI);
  double sum_gap = 0, max_gap = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    const int strips = 5 + t % 8;
    std::vector<Eigen::Vector3d> ends = {{0, 0, 0}, {0, 0, 0}};
    for (int s = 0; s < strips; ++s) {
      const Eigen::Vector3d a(u(rng), u(rng), u(rng) / 2);
      const double th = angle(rng), l = len(rng);
      ends.push_back(a);
      ends.push_back(a + Eigen::Vector3d(std::cos(th), std::sin(th), 0) * l);
    }
    const int m = static_cast<int>(ends.size());
    std::vector<double> matrix(static_cast<size_t>(m) * m, nook::planner::kInfeasibleCost);
    for (int a = 0; a < m; ++a) {
      for (int b = 0; b < m; ++b) {
        if ((a >> 1) == (b >> 1)) continue;
        const Eigen::Vector3d d = ends[b] - ends[a];
        matrix[a * m + b] = d.head<2>().norm() + 3 * std::abs(d.z());
      }
    }
    const auto problem = nook::planner::TourProblem::FromMatrix(m / 2, matrix, {});
    const double exact = nook::planner::SolveTourExact(problem).cost;
    nook::planner::TourOptions options;
    options.max_kicks = 1000;
    options.seed = t + 1;
    const double heuristic = nook::planner::SolveTourHeuristic(problem, options).cost;
    const double gap = heuristic / exact - 1;
    sum_gap += gap;
    max_gap = std::max(max_gap, gap);
  }
  std::printf("\nrandom strip instances (5-12 strips, %d): heuristic vs exact mean gap %.3f %%, max %.3f %%\n", trials,
              100 * sum_gap / trials, 100 * max_gap);
  return 0;
}
