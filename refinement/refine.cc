#include "refinement/refine.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/logging.h"

namespace nook::refinement {
namespace {

using nlohmann::json;

json Vector(const Eigen::Vector3d& v) {
  const Eigen::Vector3d r = Round6(v);
  return {r.x(), r.y(), r.z()};
}

// plan.stats["gap_filling"]: what it added, and what it shows it cannot reach, by reason, with
// the largest such patches.
json GapFillingStats(const GapFillingReport& filled) {
  constexpr size_t kMaxListedPatches = 20;
  json by_reason = json::object();
  json patches = json::array();
  for (const UnreachablePatch& patch : filled.unreachable) {
    const std::string reason = UnreachableReasonName(patch.reason);
    by_reason[reason] = Round6(by_reason.value(reason, 0.0) + patch.area_m2);
    if (patches.size() < kMaxListedPatches) {
      patches.push_back({{"aim_m", Vector(patch.aim_m)},
                         {"normal", Vector(patch.normal)},
                         {"area_m2", Round6(patch.area_m2)},
                         {"object", patch.object},
                         {"reason", reason}});
    }
  }
  return {{"coverage_before", Round6(filled.coverage_before)},
          {"coverage_after", Round6(filled.coverage_after)},
          {"target_area_m2", Round6(filled.target_area_m2)},
          {"viewpoints_added", filled.viewpoints_added},
          {"rounds", filled.rounds},
          {"candidates", filled.candidates_tried},
          {"budget_exhausted", filled.budget_exhausted},
          {"unreachable_area_m2_by_reason", by_reason},
          {"unreachable_patches", patches}};
}

}  // namespace

void PlanningOptions::Check() const {
  strips.Check();
  gap_filling.Check();
}

void RefinePlan(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const GapFillingOptions& options,
                Plan* plan) {
  if (!options.enabled) {
    for (const PhotographicObjectSpec& object : mission.objects) {
      if (!object.convergent.corners && !object.convergent.eaves) continue;
      plan->warnings.push_back({object.index, "convergent.corners / convergent.eaves come from gap filling, which is "
                                              "switched off: no corner or eave shots were added"});
      NOOK_LOG(kWarning) << object.json_path << ": " << plan->warnings.back().message;
    }
    return;
  }
  const GapFillingReport filled = FillCoverageGaps(mission, mesh, caster, options, plan);
  plan->stats["gap_filling"] = GapFillingStats(filled);
  planner::CountObjectShots(plan);
  if (filled.viewpoints_added > 0) {
    NOOK_LOG(kInfo) << "gap filling: " << filled.viewpoints_added << " viewpoints added, target coverage "
                    << Round6(100 * filled.coverage_before) << " % -> " << Round6(100 * filled.coverage_after) << " %";
  }
}

Plan PlanAndRefine(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const PlanningOptions& options,
                   ProgressReporter* progress) {
  options.Check();
  Plan plan = planner::PlanMission(mission, mesh, caster, options.strips, progress);
  RefinePlan(mission, mesh, caster, options.gap_filling, &plan);
  return plan;
}

}  // namespace nook::refinement
