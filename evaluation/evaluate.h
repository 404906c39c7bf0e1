// Evaluation of a plan against its proxy: the library call behind `nook evaluate`
// (docs/evaluation.md). Works on any plan.json (nook's, a baseline, a hand-edited one): only the
// viewpoints, the camera, the requirements and, when present, the mission's objects are used.
//
// Scale: views are streamed (memory holds one view's rays plus the observations, which grow with
// the surface each view sees, not with views x triangles); `shard_index/shard_count` evaluates a
// contiguous share of the views and WriteShard/ReadShards merge the shares exactly.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "evaluation/exposure.h"
#include "evaluation/mission_metrics.h"
#include "evaluation/surface_samples.h"
#include "evaluation/target_surface.h"
#include "evaluation/triangle_metrics.h"
#include "evaluation/visibility.h"

namespace nook::evaluation {

struct EvaluateOptions {
  EvaluationSpec spec;             // thresholds: the mission's (MissionOfPlan)
  VisibilityOptions visibility;    // max_incidence_deg is taken from spec
  double max_range_factor = 10.0;  // max_range_m = factor x stand-off (when visibility's is infinite)
  double dmax_factor = 2.0;        // Smith dmax = factor x stand-off
  EvaluationTargetSpec selection;  // replaces the per-object target rule when not empty (else the mission's)
  TargetRuleOptions target_rules;  // region_margin_m is taken from spec
  int shard_index = 0;             // evaluate views [K V / N, (K + 1) V / N)
  int shard_count = 1;
  bool show_progress = true;
  // Throws nook::InputError naming the option when a value is out of range.
  void Validate() const;
};

// Default options with the mission's thresholds (mission.evaluation) and the gimbal's upward
// limit (which undersides are target): what `nook evaluate` and gap filling both start from.
EvaluateOptions OptionsForMission(const Mission& mission);

// The exposure rule's limits from the evaluation's (the gimbal's upward limit, the incidence, the
// clearance a camera under an underside keeps).
ExposureOptions ExposureOf(const EvaluateOptions& options);

// Camera centres of every viewpoint in Plan::Viewpoints() order.
std::vector<Eigen::Vector3d> ViewCenters(const Plan& plan);

// Traces the views of this shard. `options` must be resolved (ResolveOptions).
ObservationLog ObserveViews(const Plan& plan, const RayCaster& caster, const SurfaceModel& model,
                            const EvaluateOptions& options);

// Surface elements are no larger than the short side of a photo's footprint at the target GSD
// divided by this, so that a footprint's edge cuts coverage at element resolution.
constexpr double kElementsPerFootprintSide = 8.0;
// The element density used: `samples_per_m2` (the mission's), or more where the footprint needs it.
double ElementDensityPerM2(const Plan& plan, double samples_per_m2);

// Fills the plan-dependent defaults (max range, region margin, incidence, the GSD limit of the
// visibility, the element density in spec.samples_per_m2) into a copy.
EvaluateOptions ResolveOptions(const Plan& plan, EvaluateOptions options);

struct Evaluation {
  EvaluateOptions options;  // resolved
  CoverageCriteria criteria;
  std::vector<double> areas_m2;  // per triangle
  std::vector<TriangleMetrics> triangles;
  std::vector<uint8_t> element_reasons;  // per element (SurfaceModel::element_begin): UncoveredReason or kUnexposedElement
  TargetSurface target;
  MissionMetrics mission;
  int views = 0;
  int64_t rays = 0;
  int64_t observations = 0;
  int64_t samples = 0;
  std::vector<std::string> warnings;
};

// Metrics from a (merged) observation log; `model` must carry its exposure (ExposedElements).
Evaluation EvaluateObservations(const Plan& plan, const Mesh& mesh, const SurfaceModel& model,
                                const ObservationLog& log, const std::vector<PhotographicObjectSpec>& objects,
                                const EvaluateOptions& options);

// The whole evaluation in memory (shard_count must be 1). `objects`: MissionOfPlan(plan).objects.
Evaluation EvaluatePlan(const Plan& plan, const Mesh& mesh, const std::vector<PhotographicObjectSpec>& objects,
                        const EvaluateOptions& options);

// coverage.json (docs/evaluation.md documents every key; deterministic: no timings).
nlohmann::ordered_json CoverageJson(const Plan& plan, const Mesh& mesh, const Evaluation& evaluation);

// Writes coverage.json, triangles.csv, coverage.ply and report.html into `dir`, each atomically.
void WriteEvaluation(const Plan& plan, const Mesh& mesh, const Evaluation& evaluation, const std::filesystem::path& dir);

// Shards: `dir`/shard.json + `dir`/observations.bin. ReadShards checks that the shards belong to
// the same plan and mesh and cover every view exactly once; throws nook::InputError otherwise.
void WriteShard(const Plan& plan, const Mesh& mesh, const EvaluateOptions& options, const ObservationLog& log,
                const std::filesystem::path& dir);
// `options` must be resolved like the shards' (the fingerprint covers views, mesh and visibility options).
ObservationLog ReadShards(const Plan& plan, const Mesh& mesh, const EvaluateOptions& options,
                          const std::vector<std::filesystem::path>& dirs);

}  // namespace nook::evaluation
