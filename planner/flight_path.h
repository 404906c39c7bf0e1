// The flight path (paper 3.5): safety check and repair of the strips, their order as a
// heterogeneous TSP (Eq. 3, tour_solver.h), obstacle-aware transitions (transitions.h), sorties
// split for the battery and the waypoint limit, and the flight statistics (flight_stats.h).
//
// BuildFlightPath takes a Plan whose strips are filled (planner or baseline) and fills plan.path,
// plan.stats and plan.warnings. Every waypoint and every leg of the path keeps
// requirements.min_clearance_m from the proxy and stays out of the no-fly volumes and inside the
// altitude limits (SafetyChecker), except the vertical take-off/landing column below the first
// safe height, which is only checked for crossing the proxy and no-fly volumes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "planner/flight_stats.h"
#include "planner/safety.h"
#include "planner/tour_solver.h"
#include "planner/transitions.h"

namespace nook::planner {

struct PathOptions {
  SafetyOptions safety;
  TransitionOptions transitions;
  TourOptions tour = DefaultTourOptions();
  EnergyModel energy;
  // Throws nook::InputError naming the option.
  void Check() const;
  // Reproducible ordering: a kick budget, the time limit only as a backstop.
  static TourOptions DefaultTourOptions() {
    TourOptions options;
    options.time_limit_s = 5.0;
    options.max_kicks = 20000;
    return options;
  }
};

struct Sortie {
  int first_waypoint = 0;  // index into plan.path (the take-off point)
  int last_waypoint = 0;   // the landing point
  std::vector<std::string> strips;
  PathStats stats;
};

struct PathSummary {
  bool ok = true;       // false when no strip could be flown
  std::string message;  // one line
  Eigen::Vector3d takeoff_m = Eigen::Vector3d::Zero();
  int strips_flown = 0;
  int strips_rejected = 0;
  std::vector<StripSafety> safety;
  TourResult tour;
  double flown_cost = 0.0;  // Eq. 3 of the path actually flown (detours after smoothing)
  int straight = 0, climbs = 0, arounds = 0;
  std::vector<Sortie> sorties;
  PathStats total;
  std::string BriefReport() const;
};

// Chooses a take-off point when the mission gives none: on the proxy's lowest level, south of
// it by stand-off + clearance + 5 m (then west, north, east), with a clear column to the safe height.
Eigen::Vector3d DefaultTakeoff(const Mission& mission, const RayCaster& caster);

// Fills plan->path, plan->stats (see docs/flight_path.md) and appends plan->warnings. Strips are
// repaired in place. Throws nook::InputError for invalid options.
PathSummary BuildFlightPath(const Mission& mission, const RayCaster& caster, Plan* plan,
                            const PathOptions& options = {});

}  // namespace nook::planner
