// nook tour INSTANCE.tsp: solve a TSPLIB instance with the strip-ordering solver (cities are
// strips of length 0, EUC_2D rounding), so the solver is checked against published optima.
#include <algorithm>
#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "planner/tour_solver.h"

namespace nook::cli {

Command MakeTourCommand() {
  return {"tour", "solve a TSPLIB instance with the strip-ordering solver (prints length: N)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook tour: solve a TSPLIB EUC_2D instance with nook's tour solver", "nook tour");
            std::string path;
            planner::TourOptions options;
            options.time_limit_s = -1.0;
            app.add_option("instance", path, "TSPLIB .tsp file (EUC_2D)")->required();
            app.add_option("--time-limit-s", options.time_limit_s,
                           "heuristic time budget (default: 0.004 s per city, 0.2-3.5 s)");
            app.add_option("--seed", options.seed, "random seed of the kicks");
            bool exact = false;
            app.add_flag("--exact", exact, "use the exact DP (at most 16 cities)");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            const planner::TsplibInstance instance = planner::ReadTsplib(path);
            const int n = static_cast<int>(instance.cities.size());
            if (options.time_limit_s < 0) options.time_limit_s = std::clamp(0.004 * n, 0.2, 3.5);
            options.exact_max_nodes = exact ? 16 : 0;
            options.Check();
            const planner::TourProblem problem = planner::TourProblem::FromPoints(instance.cities, true);
            const planner::TourResult result = planner::SolveTour(problem, options);
            std::printf("name: %s\ncities: %d\nmethod: %s\nkicks: %lld\nseconds: %.3f\nlower_bound: %.0f\n",
                        instance.name.c_str(), n, result.method.c_str(), static_cast<long long>(result.kicks),
                        result.seconds, result.lower_bound);
            std::printf("tour:");
            for (int entry : result.entries) std::printf(" %d", (entry >> 1) + 1);
            std::printf("\nlength: %.0f\n", result.cost);
            return 0;
          }};
}

}  // namespace nook::cli
