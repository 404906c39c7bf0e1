// Strip ordering as a heterogeneous TSP (paper 3.5, Eq. 3): every strip is a tour node with two
// entry ends, so each pair of strips has four transition costs; node 0 is the take-off (depot).
//
// Ends: node i owns ends 2i and 2i+1. A node flown "in at end e" leaves at end e^1. The cost of a
// transition leaving at end a and arriving at end b is Cost(a, b); it must be symmetric
// (Cost(a, b) == Cost(b, a): flying a transition backwards between the same ends costs the same,
// which holds for Eq. 3 and for detours that are the same path reversed). A node's own cost (the
// strip flown) does not depend on its direction. Infeasible transitions cost kInfeasibleCost.
//
// Solvers: SolveTourExact is a DP over subsets x (node, entry end) (Held-Karp, O(2^n n^2)), for
// ground truth up to ~13 nodes. SolveTourHeuristic is nearest-neighbour construction, then
// 2-opt and Or-opt moves (segments of 1-3 nodes, both directions) on neighbour lists with
// don't-look bits, then iterated local search with local segment-swap (double-bridge) kicks,
// bounded by time and kicks. Both report a lower bound (Held-Karp 1-tree with subgradient
// ascent on node-level costs min over the four end pairs).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace nook::planner {

// Stand-in for an infinite cost (a transition through the model that no detour avoids); finite so
// sums stay ordered.
constexpr double kInfeasibleCost = 1e15;

class TourProblem {
 public:
  // Dense symmetric end-cost matrix, (2 n) x (2 n) row-major; node_costs has n entries.
  static TourProblem FromMatrix(int num_nodes, std::vector<double> end_costs,
                                std::vector<double> node_costs);
  // Zero-length nodes at 2D points (TSPLIB cities); `tsplib_round`: d = (int)(|pq| + 0.5)
  // (EUC_2D, TSPLIB95 DOC 2.1). Node 0 (the first point) is the depot.
  static TourProblem FromPoints(std::vector<Eigen::Vector2d> points, bool tsplib_round);

  int num_nodes() const { return num_nodes_; }
  int num_ends() const { return 2 * num_nodes_; }
  double Cost(int end_a, int end_b) const {
    if (!points_.empty()) {
      const double d = (points_[end_a >> 1] - points_[end_b >> 1]).norm();
      return round_ ? static_cast<double>(static_cast<int64_t>(d + 0.5)) : d;
    }
    return matrix_[static_cast<size_t>(end_a) * num_ends() + end_b];
  }
  double NodeCost(int node) const { return node_costs_.empty() ? 0.0 : node_costs_[node]; }
  bool integral() const { return round_; }

 private:
  int num_nodes_ = 0;
  std::vector<double> matrix_;
  std::vector<double> node_costs_;
  std::vector<Eigen::Vector2d> points_;
  bool round_ = false;
};

struct TourOptions {
  double time_limit_s = 1.0;    // heuristic wall-clock budget (lower bound included)
  int64_t max_kicks = -1;       // ILS kicks; -1: until the time limit. Set for reproducible plans.
  int exact_max_nodes = 13;     // SolveTour uses the DP up to this many nodes (depot included)
  int neighbours = 16;          // neighbour-list length in ends (two per nearby node)
  int max_kick_segment = 50;    // nodes per swapped segment in a kick
  uint64_t seed = 1;
  bool lower_bound = true;
  // Throws nook::InputError naming the option.
  void Check() const;
};

struct TourResult {
  // Entry end of each node in visiting order, starting with the depot; node i is left at entry^1.
  std::vector<int> entries;
  double cost = 0.0;         // transitions + node costs
  double lower_bound = 0.0;  // valid lower bound on the optimum (0 when not computed)
  bool exact = false;        // proven optimal (DP)
  bool feasible = true;      // false when the tour uses a kInfeasibleCost transition
  int64_t kicks = 0;
  double seconds = 0.0;
  std::string method;  // "exact-dp" or "ils"
};

// Cost of a tour given as entry ends (as TourResult::entries); throws when it is not a tour.
double TourCost(const TourProblem& problem, const std::vector<int>& entries);

TourResult SolveTourExact(const TourProblem& problem);
TourResult SolveTourHeuristic(const TourProblem& problem, const TourOptions& options = {});
// Exact for up to options.exact_max_nodes nodes, else heuristic.
TourResult SolveTour(const TourProblem& problem, const TourOptions& options = {});

// Held-Karp 1-tree bound (subgradient ascent) within `time_limit_s`; `upper_bound` steers the step.
double TourLowerBound(const TourProblem& problem, double upper_bound, double time_limit_s);

// A TSPLIB instance (EUC_2D / ATT-free subset): NAME and the city coordinates.
struct TsplibInstance {
  std::string name;
  std::vector<Eigen::Vector2d> cities;
};
// Reads NAME, DIMENSION, EDGE_WEIGHT_TYPE (EUC_2D only) and NODE_COORD_SECTION. Throws
// nook::InputError "<file>: <what>".
TsplibInstance ReadTsplib(const std::string& path);

}  // namespace nook::planner
