// Take-off sites: where each strip is flown from.
//
// A mission may name its sites (`flight.takeoff_m`: one point or a list); each strip is then
// flown from the nearest one (horizontal distance to the strip's middle viewpoint). Without any,
// the strips are grouped by single linkage (strips closer than `cluster_gap_m` share a site, a
// group wider than `max_site_extent_m` is split into tiles of that side) and each group gets a
// take-off point beside its own viewpoints, not beside the whole model: a pair
// of buildings in a city model is flown from the street next to them, not from 10 km away.
//
// A chosen point stands on the ground (GroundModel::HeightAt) next to the photos it serves,
// outside every solid, with a clear vertical column up to the first height where flying is safe
// (SafeHeight).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/ground_model.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "planner/safety.h"

namespace nook::planner {

struct TakeoffSiteOptions {
  // Strips farther apart than this (closest viewpoints, horizontally) fly from separate sites
  // when the mission names none: a 250 m ferry at 5 m/s is most of a minute each way, per sortie.
  double cluster_gap_m = 250.0;
  // A group wider than this (a district, whose buildings all stand within the gap of the next)
  // is split into tiles of this side, each flown from its own site: the pilot keeps the drone
  // in sight, and a sortie's ferry stays short.
  double max_site_extent_m = 300.0;
  // The first candidate stands this far beyond the clearance outside the strips' viewpoints; each
  // further ring adds ring_step_m.
  double first_offset_m = 5.0;
  double ring_step_m = 10.0;
  int rings = 8;
  // Transit margin above the clearance for the safe height (as TransitionOptions::margin_m).
  double margin_m = 0.5;
};

struct TakeoffSite {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  std::vector<int> strips;  // indices into the plan's strips, ascending
};

// The lowest point of the column above `takeoff` from which flying is safe (clearance, AGL,
// min altitude), or nothing below the maximum altitude.
std::optional<Eigen::Vector3d> SafeHeight(const SafetyChecker& safety, const Eigen::Vector3d& takeoff,
                                          double margin_m);
// How far a take-off point may lie inside the ground it stands on (rounding, survey error).
constexpr double kTakeoffSurveyToleranceM = 0.5;
// The take-off column [takeoff, top] crosses no surface (from kTakeoffSurveyToleranceM above
// the take-off point) and `top` is safe.
bool ColumnClear(const SafetyChecker& safety, const Eigen::Vector3d& takeoff, const Eigen::Vector3d& top);

// A take-off point beside `viewpoints` (those it serves), on the ground: of the candidates
// behind the cameras and on rings about their box (south first), the nearest to a viewpoint but
// no nearer than clearance + first_offset_m, outside every solid, with a clear column. Nothing
// when no candidate has one.
std::optional<Eigen::Vector3d> TakeoffBeside(const Mission& mission, const RayCaster& caster,
                                             const GroundModel& ground, const std::vector<const Viewpoint*>& viewpoints,
                                             const TakeoffSiteOptions& options = {});

// The sites and the strips each flies (strips without viewpoints are in none). `ground` is the
// field of the mesh alone (the sites are not known yet). Deterministic.
std::vector<TakeoffSite> ChooseTakeoffSites(const Mission& mission, const RayCaster& caster,
                                            const GroundModel& ground, const std::vector<Strip>& strips,
                                            const TakeoffSiteOptions& options = {});

// Where heights are measured from before the sites are chosen (gap filling): the first named
// site, else the ground beneath the middle of the plan's viewpoints.
Eigen::Vector3d AltitudeAnchor(const Mission& mission, const GroundModel& ground, const Plan& plan);

}  // namespace nook::planner
