// Transitions between strips (paper 3.5): straight where the segment is clear, otherwise the
// cheapest collision-free detour by Eq. 3 among a climb-over (up to the lowest clear altitude,
// across, down) and a path around on a voxel grid of free space (Dijkstra/A*, 26-neighbour,
// string-pulled). Every candidate is checked with SafetyChecker::SegmentSafe, so no-fly volumes
// and altitude limits are respected; no candidate -> infeasible (cost kInfeasibleCost).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/mission.h"
#include "planner/safety.h"
#include "planner/tour_solver.h"

namespace nook::planner {

// Paper Eq. 3: cost = alpha * horizontal + beta * vertical + gamma * turn (rad).
struct CostWeights {
  double alpha = 1.0;
  double beta = 3.0;
  double gamma = 2.0;
  static CostWeights From(const FlightSpec& flight) {
    return {flight.cost_alpha, flight.cost_beta, flight.cost_gamma};
  }
};

// Eq. 3 along a polyline, with the turns from `in_dir` (direction flown on arrival at the first
// point; zero: none) into the first leg, between legs, and from the last leg into `out_dir`
// (direction flown after the last point; zero: none). Legs shorter than 1 mm are skipped.
double PolylineCost(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& in_dir,
                    const Eigen::Vector3d& out_dir, const CostWeights& weights);

struct TransitionOptions {
  double margin_m = 0.5;     // detours keep clearance + margin from the proxy
  double voxel_m = 0.0;      // grid cell; 0: max(1, clearance / 2), coarsened to <= max_voxels
  int max_voxels = 200000;  // one Dijkstra per strip end runs over them
  double climb_step_m = 1.0;
  bool use_grid = true;
  void Check() const;
};

struct Transition {
  std::vector<Eigen::Vector3d> points;  // from a to b, both included
  std::string kind;                     // "straight", "climb", "around", "none"
  bool feasible = false;
  double cost = kInfeasibleCost;        // Eq. 3 incl. end turns
};

class TransitionPlanner {
 public:
  // `region_min/max_m`: the space detours may use (the grid covers it).
  TransitionPlanner(const SafetyChecker& safety, const CostWeights& weights,
                    const Eigen::Vector3d& region_min_m, const Eigen::Vector3d& region_max_m,
                    const TransitionOptions& options = {});
  ~TransitionPlanner();

  // The cheapest safe path from a to b. `in_dir`/`out_dir` as in PolylineCost.
  Transition Plan(const Eigen::Vector3d& a, const Eigen::Vector3d& in_dir, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& out_dir) const;

  // Grid distances (Eq. 3 without turns) from each source to each target point; infinity when
  // unreachable. One Dijkstra per source (parallel), so the ordering's n^2 detours cost 2n searches.
  // `wanted[s]` (optional) lists the targets source s needs; its search stops once they are settled.
  std::vector<std::vector<double>> GridCosts(const std::vector<Eigen::Vector3d>& sources,
                                             const std::vector<Eigen::Vector3d>& targets,
                                             const std::vector<std::vector<int>>* wanted = nullptr) const;
  // The grid path a -> b, string-pulled; empty when none.
  std::vector<Eigen::Vector3d> GridPath(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // The lowest climb-over a -> b; empty when none.
  std::vector<Eigen::Vector3d> ClimbOver(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  const SafetyChecker& safety() const { return safety_; }
  const CostWeights& weights() const { return weights_; }
  double margin_m() const { return options_.margin_m; }

  struct Grid;  // free-space voxels (transitions.cc)

 private:
  const Grid& GetGrid() const;

  const SafetyChecker& safety_;
  CostWeights weights_;
  Eigen::Vector3d region_min_m_, region_max_m_;
  TransitionOptions options_;
  mutable std::unique_ptr<Grid> grid_;
};

}  // namespace nook::planner
