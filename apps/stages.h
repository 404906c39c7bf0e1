// The pipeline's stages as library calls (issue #15), the way COLMAP's controllers call its
// library: `nook run` calls these with options it builds from the mission, and each command_*.cc
// only turns its flags into the same options. Every stage writes the options it ran with beside
// its outputs (options.json: nook's version, the stage, its inputs and every effective setting),
// so an output can always be traced to how it was made.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/plan_writer.h"
#include "core/plan.h"
#include "evaluation/evaluate.h"
#include "refinement/refine.h"
#include "renderer/image_set.h"
#if NOOK_HAVE_ORTHO
#include "ortho/ortho.h"
#endif

namespace nook::cli {

// The name of the effective-options file each stage writes into its output folder.
inline constexpr const char* kStageOptionsFile = "options.json";

// nook plan: strips, gap filling, path and exports of a mission into out_dir.
struct PlanStageOptions {
  std::filesystem::path mission;
  std::filesystem::path out_dir;
  refinement::PlanningOptions planning;
};
struct PlanStageResult {
  Plan plan;
  PlanOutcome outcome;  // exit_code: 0 flyable, 1 nothing flyable, 2 infeasible or violations
  double seconds = 0.0;
};
PlanStageResult RunPlanStage(const PlanStageOptions& options);

// nook render: every planned photo of a plan (images.out_dir is the output folder).
struct RenderStageOptions {
  std::filesystem::path plan;
  ImageSetOptions images;
};
ImageSetSummary RunRenderStage(const RenderStageOptions& options);

// nook evaluate: the mission's thresholds (from the plan) with these overrides on top.
struct EvaluationOverrides {
  std::optional<double> max_incidence_deg, gsd_tolerance, min_parallax_deg, samples_per_m2, region_margin_m;
  std::optional<int> min_views;
};
struct EvaluateStageOptions {
  std::filesystem::path plan;
  std::filesystem::path out_dir;
  EvaluationOverrides overrides;
  EvaluationTargetSpec selection;  // replaces the objects' target rules when not empty
  int shard_index = 0, shard_count = 1;  // shard_count > 1: write a shard, not the outputs
  std::vector<std::filesystem::path> merge;  // shard folders to merge instead of tracing
};
struct EvaluateStageResult {
  bool shard = false;                  // a shard was written (no coverage yet)
  evaluation::CoverageSummary target;  // the mission's target coverage (not for a shard)
  std::vector<std::string> warnings;
  int views = 0;
  int64_t rays = 0;
  size_t observations = 0;
  double trace_seconds = 0.0, seconds = 0.0;
};
EvaluateStageResult RunEvaluateStage(const EvaluateStageOptions& options);

#if NOOK_HAVE_ORTHO
// nook ortho: the options the mission's `ortho` section gives for `view` (its own view when
// empty). ortho.extent_m belongs to the mission's view kind: another kind does not take it.
OrthoOptions OrthoOptionsForView(const Mission& mission, const std::string& view);
// Renders and writes the view's images into options.out_dir (with options.json).
OrthoSummary RunOrthoStage(const Mission& mission, const OrthoOptions& options);
#endif

// "color,depth,normal,id" (any of them) into the image set's outputs; throws nook::InputError.
void ParseImageOutputs(const std::string& list, ImageSetOptions* options);

// nook compare: the plans and evaluations in `inputs` side by side (Markdown, returned); with an
// out_dir also compare.json, compare.md and compare.html there.
std::string RunCompareStage(const std::vector<std::string>& inputs, const std::filesystem::path& out_dir);

// nook baseline KIND: one conventional plan (orbit, structure-scan, oblique-grid) into out_dir.
PlanStageResult RunBaselineStage(const std::string& kind, const std::filesystem::path& mission,
                                 const std::filesystem::path& out_dir);

}  // namespace nook::cli
