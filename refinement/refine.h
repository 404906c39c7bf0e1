// Plan refinement: the layer above the planner (the strips of paper 3.4) and the evaluation (the
// coverage rule of `nook evaluate`). The planner knows nothing of the evaluation; this layer
// measures the finished strip plan with it and adds the shots the strips leave out
// (gap_filling.h), so that what `nook plan` promises is what `nook evaluate` reports.
#pragma once

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/progress.h"
#include "core/ray_caster.h"
#include "planner/planner.h"
#include "refinement/gap_filling.h"

namespace nook::refinement {

struct PlanningOptions {
  planner::PlannerOptions strips;
  GapFillingOptions gap_filling;
  void Check() const;  // throws nook::InputError naming the option
};

// Fills `plan` (strips final) with gap-filling shots and records what they did in
// plan.stats["gap_filling"] (coverage before/after, what cannot be reached and why) and in the
// objects' shot counts. Does nothing but warn about convergent shots when gap filling is off.
void RefinePlan(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const GapFillingOptions& options,
                Plan* plan);

// planner::PlanMission, then RefinePlan: the plan `nook plan` writes.
Plan PlanAndRefine(const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                   const PlanningOptions& options = {}, ProgressReporter* progress = nullptr);

}  // namespace nook::refinement
