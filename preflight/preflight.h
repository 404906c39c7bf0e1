// The independent preflight of a plan (`nook check PLAN.json`, issue 14).
//
// A plan that hits a wall is a broken drone and a damaged monument, so before a plan is exported or
// flown every waypoint of plan.path, every straight leg between consecutive waypoints of a sortie and
// every viewpoint of every strip is checked again by code that shares no logic with the planner's
// safety module (planner/safety.*, planner/flight_path.cc). Only the mesh queries of core are shared:
// RayCaster::Nearest, Intersect and Occluded, and the ground height field (core/ground_model.h).
// A hand-edited plan.json goes through the same checks. docs/flight_path.md "Preflight" lists each
// rule with its tolerance and what is exempt.
//
// Frames: the proxy frame (local ENU, metres, Z up); altitudes are relative to each sortie's
// take-off point (its first waypoint). Naming of points in messages:
//   "sortie S waypoint W (photo VIEWPOINT)": plan.path[W] (0-based index into plan.path, the
//     `path.waypoints` array of plan.json), in sortie S (1-based, plan.stats.sorties[S-1]);
//   "sortie S leg W-W+1": the straight leg from plan.path[W] to plan.path[W+1];
//   "strip STRIP viewpoint VIEWPOINT": a viewpoint of plan.strips.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/ground_model.h"
#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "preflight/limits.h"

namespace nook::preflight {

// Rule names (Violation::rule).
inline constexpr const char* kRuleClearance = "clearance";        // nearest proxy distance >= min_clearance_m
inline constexpr const char* kRuleCrossing = "crossing";          // a leg passes through the proxy
inline constexpr const char* kRuleInside = "inside";              // a point inside a closed solid
inline constexpr const char* kRuleAgl = "agl";                    // height above the ground >= min AGL
inline constexpr const char* kRuleAltitude = "altitude";          // flight.min/max_altitude_m
inline constexpr const char* kRuleNoFly = "no_fly";               // flight.no_fly prisms
inline constexpr const char* kRuleGimbal = "gimbal";              // photo pitch within mission and aircraft range
inline constexpr const char* kRuleBattery = "battery";            // sortie time within the usable battery
inline constexpr const char* kRuleWaypoints = "waypoints";        // flight.max_waypoints, export format limits
inline constexpr const char* kRuleGeoreference = "georeference";  // the CRS and the accuracy of its operation
inline constexpr const char* kRuleFeasible = "feasible";          // plan.stats.feasible == false
inline constexpr const char* kRulePlan = "plan";                  // the plan itself: sorties, mission, path

struct PreflightOptions {
  // A distance rule is violated when the value is below its limit by more than this (1 mm).
  double tolerance_m = 0.001;
  // Smallest step of the leg sampling. Steps are the free distance to the nearest limit (every
  // term is Lipschitz, below), never less than this: a violation of depth tolerance_m +
  // min_step_m / 2 anywhere along a leg is always found.
  double min_step_m = 0.002;
  // Step while inside a violation, to locate the worst point of it (within half this).
  double violation_step_m = 0.01;
  // Take-off column: consecutive waypoints within this horizontal distance of the take-off point
  // (and, for the landing, of the landing point) form the vertical climb and descent.
  double column_xy_tolerance_m = 0.05;
  // The take-off point may lie on the proxy's ground: the crossing test of a column leg starts this
  // far above it (and stops this far above the landing point).
  double column_ground_offset_m = 0.01;
  // Geo-reference: the accuracy of the PROJ operation must be at most this fraction of the
  // clearance (0.5 x min_clearance_m: a point kept at the clearance in the proxy frame keeps at
  // least half of it in the world).
  double georeference_accuracy_fraction = 0.5;
  // Flight-time model (limits.h SortieFlightTime): fixed take-off + landing allowance and the
  // vertical speed limits.
  FlightTimeModel time_model;
  // A sortie whose plan.stats time_s differs from our estimate by more than this fraction is
  // reported as a warning.
  double stats_disagreement_fraction = 0.2;
  // Export formats whose waypoint limits apply (limits.h ExportLimits). Default: every format
  // nook writes (planner/exports.cc). They apply only when the plan is geo-referenced
  // (proxy.crs set), since only then these files are written.
  std::vector<ExportFormat> export_formats = DefaultExportFormats();
  // Litchi uploads missions longer than 99 waypoints in 99-waypoint blocks chained in flight
  // (Litchi 4.24 and later; the RC link is needed at each block): with this true that is a warning,
  // with false a violation.
  bool litchi_chaining = true;
  // The ground height field (AGL rule).
  GroundModelOptions ground;
};

// One broken rule at one place.
struct Violation {
  std::string rule;     // kRule*
  std::string where;    // "sortie 2 waypoint 17 (photo o1_s03_v007)", "sortie 1 leg 16-17", "sortie 2", "plan"
  std::string message;  // one line: where, position, what is wrong and the limit
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // proxy frame; the worst point of a leg
  int sortie = -1;                                       // 1-based; -1 when not about one sortie
  int waypoint = -1;      // index into plan.path (the leg's first waypoint); -1 when none
  std::string viewpoint;  // viewpoint id when about a photo; "" otherwise
};

// What CheckPlan found and how much it checked (Ceres-style summary).
struct PreflightReport {
  std::vector<Violation> violations;
  std::vector<std::string> warnings;
  // Counts of what was checked.
  int sorties = 0;
  int waypoints = 0;
  int legs = 0;
  int viewpoints = 0;       // strip viewpoints checked as points
  int64_t leg_samples = 0;  // points sampled along legs (clearance and AGL)
  int64_t inside_rays = 0;  // rays cast by the inside test
  double min_clearance_found_m = std::numeric_limits<double>::infinity();  // closest approach checked (non-exempt)
  std::vector<double> sortie_time_s;                                       // our estimate per sortie

  bool ok() const { return violations.empty(); }
  // {"ok", "violations": [{rule, where, message, position_m, sortie, waypoint, viewpoint}],
  //  "warnings": [...], "checked": {...}}.
  nlohmann::ordered_json ToJson() const;
  // "preflight: OK|N violation(s) (rules...), W warning(s); checked ...", one line.
  std::string BriefReport() const;
  // Count of violations of one rule.
  int Count(const std::string& rule) const;
};

// Checks `plan` against `mission` (limits, flight model), the proxy `mesh` and its `caster` (built
// over the same mesh). Never throws for a bad plan: everything found is in the report.
PreflightReport CheckPlan(const Plan& plan, const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                          const PreflightOptions& options = {});

}  // namespace nook::preflight
