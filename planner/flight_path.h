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
#include "planner/takeoff_sites.h"
#include "planner/tour_solver.h"
#include "planner/transitions.h"

namespace nook::planner {

struct PathOptions {
  SafetyOptions safety;
  TakeoffSiteOptions sites;
  TransitionOptions transitions;
  TourOptions tour = DefaultTourOptions();
  EnergyModel energy;
  // Every sortie also spends this on the ground-to-air climb and the landing, beyond its legs
  // (spool-up, the controllers' own take-off and landing). A sortie fits the battery when its
  // flight time plus this is within flight.battery_minutes less the reserve. The preflight
  // (preflight/limits.h) charges the same 20 s.
  double takeoff_landing_allowance_s = 20.0;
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
  int site = 0;  // index into PathSummary::sites
  PathStats stats;
};

struct PathSummary {
  bool ok = true;       // false when no strip could be flown
  std::string message;  // one line
  // False when a sortie needs more than the battery gives (after the reserve) or more waypoints
  // than flight.max_waypoints; `infeasible` names each such sortie with its figures.
  bool feasible = true;
  std::vector<std::string> infeasible;
  Eigen::Vector3d takeoff_m = Eigen::Vector3d::Zero();  // the first site
  std::vector<Eigen::Vector3d> sites;                   // take-off sites, planner/takeoff_sites.h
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

// Fills plan->path, plan->stats (see docs/flight_path.md) and appends plan->warnings. Strips are
// repaired in place. Each take-off site (planner/takeoff_sites.h) flies its own strips in its own
// sorties. Throws nook::InputError for invalid options; an infeasible plan is reported in the
// summary and in plan->stats["feasible"], not thrown.
PathSummary BuildFlightPath(const Mission& mission, const RayCaster& caster, Plan* plan,
                            const PathOptions& options = {});

}  // namespace nook::planner
