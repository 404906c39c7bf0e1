// The end of every command that makes a plan (`nook plan`, `nook baseline`): the safe, ordered
// path, plan.json, the independent preflight (nook check), and the flight-controller exports,
// written only for a plan that is feasible and passes the preflight.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "planner/flight_path.h"

namespace nook::cli {

struct PlanOutcome {
  planner::PathSummary path;
  std::vector<std::string> violations;  // preflight findings, one line each
  // 0 flyable; 1 no strip can be flown; 2 infeasible (battery, waypoints) or preflight violations.
  int exit_code = 0;
};

// The checks of the mission against its model that need no planning (core/mission_checks.h):
// warnings are logged, the first error is thrown as nook::InputError.
void CheckMissionOrThrow(const Mission& mission, const Mesh& mesh);

// Builds the path of `plan`, writes DIR/plan.json (atomically; `"feasible": false` when a limit is
// broken), runs the preflight, and writes the exports only when the plan is flyable. Prints what
// stops a flight on stderr, one line each. Refuses a DIR whose plan.json is the mission file.
PlanOutcome FinishPlan(const Mission& mission, const Mesh& mesh, const RayCaster& caster, Plan* plan,
                       const std::filesystem::path& dir);

}  // namespace nook::cli
