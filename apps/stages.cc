#include "apps/stages.h"

#include <chrono>

#include <nlohmann/json.hpp>

#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/progress.h"
#include "core/ray_caster.h"
#include "core/version.h"
#include "evaluation/compare.h"
#include "evaluation/exposure.h"
#include "planner/baselines.h"
#include "renderer/backend.h"

namespace nook::cli {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// options.json: what made the outputs beside it.
void WriteStageOptions(const fs::path& dir, const std::string& stage, const ordered_json& inputs,
                       const ordered_json& settings, const std::string& file_name = kStageOptionsFile) {
  const ordered_json document = {{"schema", "nook.stage_options"}, {"version", 1}, {"nook", Version()},
                                 {"stage", stage},                 {"inputs", inputs}, {"options", settings}};
  CreateDirectories(dir);
  WriteFileAtomically(dir / file_name, document.dump(1) + "\n");
}

ordered_json TargetJson(const EvaluationTargetSpec& target) {
  ordered_json region = ordered_json::array();
  for (const Eigen::Vector2d& p : target.region_m) region.push_back({p.x(), p.y()});
  return {{"groups", target.groups},
          {"materials", target.materials},
          {"region_m", region},
          {"normal", target.normal ? ordered_json{target.normal->x(), target.normal->y(), target.normal->z()}
                                   : ordered_json(nullptr)},
          {"normal_max_angle_deg", target.normal_max_angle_deg},
          {"all", target.all}};
}

ordered_json EvaluateOptionsJson(const evaluation::EvaluateOptions& o) {
  const EvaluationSpec& s = o.spec;
  return {{"max_incidence_deg", s.max_incidence_deg},
          {"min_views", s.min_views},
          {"gsd_tolerance", s.gsd_tolerance},
          {"min_parallax_deg", s.min_parallax_deg},
          {"region_margin_m", s.region_margin_m},
          {"samples_per_m2", s.samples_per_m2},
          {"mission_target", TargetJson(s.target)},
          {"selection", TargetJson(o.selection)},
          {"max_range_m", std::isfinite(o.visibility.max_range_m) ? ordered_json(o.visibility.max_range_m)
                                                                   : ordered_json("unlimited")},
          {"gsd_limit_m", std::isfinite(o.visibility.gsd_limit_m) ? ordered_json(o.visibility.gsd_limit_m)
                                                                   : ordered_json("none")},
          {"max_range_factor", o.max_range_factor},
          {"dmax_factor", o.dmax_factor},
          {"shard", {o.shard_index, o.shard_count}}};
}

ordered_json PlanningOptionsJson(const refinement::PlanningOptions& o) {
  const refinement::GapFillingOptions& g = o.gap_filling;
  return {{"gap_filling",
           {{"enabled", g.enabled},
            {"max_rounds", g.max_rounds},
            {"max_patches_per_round", g.max_patches_per_round},
            {"tilts_deg", g.tilts_deg},
            {"directions_per_tilt", g.directions_per_tilt},
            {"max_added_fraction", g.max_added_fraction},
            {"min_gain_m2", g.min_gain_m2},
            {"min_gain_fraction", g.min_gain_fraction},
            {"min_gain_footprint_fraction", g.min_gain_footprint_fraction},
            {"safety_margin_m", g.safety_margin_m}}},
          {"strips", {{"search_fraction", o.strips.search_fraction}}}};
}

ordered_json ImageSetOptionsJson(const ImageSetOptions& o) {
  return {{"backend", RenderBackendName(o.render.backend)},
          {"shading", o.render.shading},
          {"world_detail", o.render.world_detail},
          {"world_detail_contrast", o.render.world_detail_contrast},
          {"msaa_samples", o.render.msaa_samples},
          {"scale", o.scale},
          {"width_px", o.width_px},
          {"outputs", {{"color", o.color}, {"depth", o.depth}, {"normal", o.normal}, {"id", o.triangle_id}}},
          {"format", o.format},
          {"jpeg_quality", o.jpeg_quality},
          {"strip", o.strip},
          {"shard", {o.shard_index, o.shard_count}},
          {"contact_sheet", o.contact_sheet},
          {"overview", o.overview}};
}

}  // namespace

PlanStageResult RunPlanStage(const PlanStageOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.planning.Check();
  const Mission mission = LoadMission(options.mission);
#if NOOK_HAVE_ORTHO
  // As `nook validate` does: a plan whose later ortho stage would refuse the mission is not started.
  ReadOrthoOptions(mission);
  ReadRunOrthoViews(mission);
#endif
  const Mesh mesh = LoadMesh(mission.proxy.path, mission.proxy.LoadOptions());
  CheckMissionOrThrow(mission, mesh);
  const RayCaster caster(mesh);
  PlanStageResult result;
  {
    ProgressReporter progress("objects planned", static_cast<int64_t>(mission.objects.size()));
    result.plan = refinement::PlanAndRefine(mission, mesh, caster, options.planning, &progress);
  }
  result.outcome = FinishPlan(mission, mesh, caster, &result.plan, options.out_dir);
  WriteStageOptions(options.out_dir, "plan", {{"mission", mission.file.string()}, {"proxy", mission.proxy.path.string()}},
                    PlanningOptionsJson(options.planning));
  result.seconds = SecondsSince(start);
  return result;
}

ImageSetSummary RunRenderStage(const RenderStageOptions& options) {
  options.images.Validate();
  const Plan plan = ReadPlan(options.plan);
  const ImageSetSummary summary = RenderImageSet(plan, options.images);
  ordered_json settings = ImageSetOptionsJson(options.images);
  settings["backend_used"] = summary.backend;
  settings["image_size_px"] = {summary.width_px, summary.height_px};
  WriteStageOptions(options.images.out_dir, "render", {{"plan", options.plan.string()}}, settings);
  return summary;
}

EvaluateStageResult RunEvaluateStage(const EvaluateStageOptions& stage) {
  const auto start = std::chrono::steady_clock::now();
  if (stage.shard_count > 1 && !stage.merge.empty()) throw InputError("--shard and --merge exclude each other");
  const Plan plan = ReadPlan(stage.plan);
  std::string mission_problem;
  const Mission mission = MissionOfPlan(plan, &mission_problem);
  if (!mission_problem.empty() && plan.mission.is_object() && !plan.mission.empty()) {
    NOOK_LOG(kWarning) << mission_problem << " (objects and evaluation thresholds fall back to defaults)";
  }
  evaluation::EvaluateOptions options = evaluation::OptionsForMission(mission);
  const EvaluationOverrides& o = stage.overrides;
  if (o.max_incidence_deg) options.spec.max_incidence_deg = *o.max_incidence_deg;
  if (o.min_views) options.spec.min_views = *o.min_views;
  if (o.gsd_tolerance) options.spec.gsd_tolerance = *o.gsd_tolerance;
  if (o.min_parallax_deg) options.spec.min_parallax_deg = *o.min_parallax_deg;
  if (o.samples_per_m2) options.spec.samples_per_m2 = *o.samples_per_m2;
  if (o.region_margin_m) options.spec.region_margin_m = *o.region_margin_m;
  options.selection = stage.selection;
  options.shard_index = stage.shard_index;
  options.shard_count = stage.shard_count;
  options.Validate();

  const bool shard = stage.shard_count > 1;
  const Mesh mesh = LoadMesh(plan.proxy.path, plan.proxy.LoadOptions());
  const evaluation::EvaluateOptions resolved = evaluation::ResolveOptions(plan, options);
  evaluation::SurfaceModel model = evaluation::BuildSurfaceModel(mesh, resolved.spec.samples_per_m2);
  evaluation::ObservationLog log;
  {
    const RayCaster caster(mesh);
    log = stage.merge.empty() ? evaluation::ObserveViews(plan, caster, model, resolved)
                              : evaluation::ReadShards(plan, mesh, resolved, stage.merge);
    if (!shard) model.exposed = evaluation::ExposedElements(model, caster, evaluation::ExposureOf(resolved));
  }
  EvaluateStageResult result;
  result.shard = shard;
  result.views = log.views;
  result.rays = log.rays;
  result.observations = log.observations.size();
  result.trace_seconds = SecondsSince(start);
  ordered_json inputs = {{"plan", stage.plan.string()}, {"proxy", plan.proxy.path.string()}};
  if (!stage.merge.empty()) {
    inputs["merged_shards"] = ordered_json::array();
    for (const fs::path& dir : stage.merge) inputs["merged_shards"].push_back(dir.string());
  }
  if (shard) {
    evaluation::WriteShard(plan, mesh, resolved, log, stage.out_dir);
  } else {
    const evaluation::Evaluation evaluation =
        evaluation::EvaluateObservations(plan, mesh, model, log, mission.objects, resolved);
    evaluation::WriteEvaluation(plan, mesh, evaluation, stage.out_dir);
    result.target = evaluation.mission.target;
    result.warnings = evaluation.warnings;
  }
  result.seconds = SecondsSince(start);
  if (!shard) {
    const ordered_json run = {{"seconds", result.seconds},
                              {"trace_seconds", result.trace_seconds},
                              {"views", log.views},
                              {"rays", log.rays},
                              {"rays_per_s", result.trace_seconds > 0 ? log.rays / result.trace_seconds : 0.0}};
    WriteFileAtomically(stage.out_dir / "run.json", run.dump(1) + "\n");
  }
  WriteStageOptions(stage.out_dir, "evaluate", inputs, EvaluateOptionsJson(resolved));
  return result;
}

#if NOOK_HAVE_ORTHO
OrthoOptions OrthoOptionsForView(const Mission& mission, const std::string& view) {
  OrthoOptions options = ReadOrthoOptions(mission);
  if (view.empty()) return options;
  const OrthoViewSpec chosen = OrthoViewSpec::Parse(view, "--view");
  // ortho.extent_m belongs to the mission's own view (a DOM's XY box, a facade's u, v): another
  // kind of view (nook run's facades) covers its own extent.
  if (chosen.kind != options.view.kind && options.extent) {
    NOOK_LOG(kInfo) << "ortho.extent_m is the mission's view's; view " << view << " covers its own extent";
    options.extent.reset();
  }
  options.view = chosen;
  return options;
}

OrthoSummary RunOrthoStage(const Mission& mission, const OrthoOptions& options) {
  options.Validate();  // before loading the proxy
  const Mesh mesh = LoadMesh(mission.proxy.path, mission.proxy.LoadOptions());
  const OrthoSummary summary = RunOrtho(mission, mesh, options);
  static const char* const kCompression[] = {"none", "deflate", "jpeg"};
  ordered_json settings = {
      {"view", options.view.Name()},
      {"gsd_m", options.gsd_m},
      {"extent", options.extent ? ordered_json{options.extent->u0, options.extent->v0, options.extent->u1,
                                               options.extent->v1}
                                : ordered_json(nullptr)},
      {"tile_px", options.tile_px},
      {"dodge", DodgeMethodName(options.dodge.method)},
      {"facade_format", options.facade_format},
      {"tiff_compression", kCompression[static_cast<int>(options.tiff.compression)]},
      {"overviews", options.overviews},
      {"grid_m", options.grid_m},
      {"scale_bar", options.scale_bar},
      {"shading", options.shading},
      {"msaa_samples", options.msaa_samples},
      {"backend", RenderBackendName(options.backend)},
      {"backend_used", summary.backend},
      {"images", summary.images.size()}};
  // One options file per view: `nook run` writes several views into one folder.
  std::string file_name = "options_" + options.view.Name() + ".json";
  for (char& c : file_name) {
    if (c == ':') c = '_';
  }
  WriteStageOptions(options.out_dir, "ortho", {{"mission", mission.file.string()}}, settings, file_name);
  return summary;
}
#endif

void ParseImageOutputs(const std::string& list, ImageSetOptions* options) {
  options->color = options->depth = options->normal = options->triangle_id = false;
  std::stringstream stream(list);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item == "color") options->color = true;
    else if (item == "depth") options->depth = true;
    else if (item == "normal") options->normal = true;
    else if (item == "id") options->triangle_id = true;
    else throw InputError("--outputs: unknown output \"" + item + "\" (color, depth, normal, id)");
  }
}

std::string RunCompareStage(const std::vector<std::string>& inputs, const fs::path& out_dir) {
  std::vector<evaluation::CompareEntry> entries;
  for (const std::string& input : inputs) entries.push_back(evaluation::LoadCompareEntry(input));
  // Folders of the same name (run1/eval, run2/eval): label them by the paths as given.
  std::set<std::string> labels;
  for (const auto& entry : entries) labels.insert(entry.label);
  if (labels.size() < entries.size()) {
    for (auto& entry : entries) entry.label = entry.source;
  }
  const std::string markdown = evaluation::CompareMarkdown(entries);
  if (!out_dir.empty()) {
    CreateDirectories(out_dir);
    WriteFileAtomically(out_dir / "compare.json", evaluation::CompareJson(entries).dump(1) + "\n");
    WriteFileAtomically(out_dir / "compare.md", markdown);
    WriteFileAtomically(out_dir / "compare.html", evaluation::CompareHtml(entries));
  }
  return markdown;
}

PlanStageResult RunBaselineStage(const std::string& kind, const fs::path& mission_path, const fs::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const Mission mission = LoadMission(mission_path);
  const Mesh mesh = LoadMesh(mission.proxy.path, mission.proxy.LoadOptions());
  CheckMissionOrThrow(mission, mesh);
  const RayCaster caster(mesh);
  PlanStageResult result;
  result.plan = planner::MakeBaselinePlan(planner::ParseBaselineKind(kind), mission, mesh, caster);
  result.outcome = FinishPlan(mission, mesh, caster, &result.plan, out_dir);
  WriteStageOptions(out_dir, "baseline", {{"mission", mission.file.string()}, {"proxy", mission.proxy.path.string()}},
                    {{"kind", kind}});
  result.seconds = SecondsSince(start);
  return result;
}

}  // namespace nook::cli
