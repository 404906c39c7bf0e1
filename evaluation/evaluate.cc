#include "evaluation/evaluate.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/progress.h"
#include "evaluation/compare.h"
#include "evaluation/exposure.h"
#include "evaluation/observation_storage.h"
#include "evaluation/report_html.h"
#include "evaluation/writers.h"

namespace nook::evaluation {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

void EvaluateOptions::Validate() const {
  auto fail = [](const std::string& what) { throw InputError("evaluation options: " + what); };
  if (!(spec.max_incidence_deg > 0 && spec.max_incidence_deg <= 90)) fail("max_incidence_deg must be in (0, 90]");
  if (spec.min_views < 1) fail("min_views must be at least 1");
  if (!(spec.gsd_tolerance >= 0)) fail("gsd_tolerance must be >= 0");
  if (!(spec.samples_per_m2 > 0)) fail("samples_per_m2 must be > 0");
  if (!(max_range_factor > 0)) fail("max_range_factor must be > 0");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    fail("shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) + ": need 0 <= K < N");
  }
}

EvaluateOptions OptionsForMission(const Mission& mission) {
  EvaluateOptions options;
  options.spec = mission.evaluation;
  options.target_rules.gimbal_pitch_max_deg = mission.flight.gimbal_pitch_max_deg;
  return options;
}

ExposureOptions ExposureOf(const EvaluateOptions& options) {
  ExposureOptions exposure;
  exposure.gimbal_pitch_max_deg = options.target_rules.gimbal_pitch_max_deg;
  exposure.max_incidence_deg = options.spec.max_incidence_deg;
  exposure.camera_clearance_m = options.target_rules.camera_clearance_m;
  return exposure;
}

std::vector<Eigen::Vector3d> ViewCenters(const Plan& plan) {
  std::vector<Eigen::Vector3d> centers;
  for (const Viewpoint* v : plan.Viewpoints()) centers.push_back(v->position_m);
  return centers;
}

double ElementDensityPerM2(const Plan& plan, double samples_per_m2) {
  const double footprint_short_m =
      plan.requirements.gsd_m * std::min(plan.camera.width_px, plan.camera.height_px);
  if (!(footprint_short_m > 0)) return samples_per_m2;
  const double side_m = footprint_short_m / kElementsPerFootprintSide;
  return std::max(samples_per_m2, 1.0 / (side_m * side_m));
}

EvaluateOptions ResolveOptions(const Plan& plan, EvaluateOptions options) {
  options.visibility.max_incidence_deg = options.spec.max_incidence_deg;
  options.spec.samples_per_m2 = ElementDensityPerM2(plan, options.spec.samples_per_m2);
  options.visibility.gsd_limit_m = (1.0 + options.spec.gsd_tolerance) * plan.requirements.gsd_m;
  options.target_rules.region_margin_m = options.spec.region_margin_m;
  options.target_rules.max_incidence_deg = options.spec.max_incidence_deg;
  options.target_rules.camera_clearance_m = plan.requirements.min_clearance_m;
  const double stand_off = plan.StandOffM();
  if (std::isinf(options.visibility.max_range_m)) options.visibility.max_range_m = options.max_range_factor * stand_off;
  // The mission's evaluation.target, unless the caller (the command line) gave a selection itself.
  const EvaluationTargetSpec& target = options.spec.target;
  if (options.selection.Empty() && !target.Empty()) options.selection = target;
  return options;
}

ObservationLog ObserveViews(const Plan& plan, const RayCaster& caster, const SurfaceModel& model,
                            const EvaluateOptions& options) {
  const std::vector<const Viewpoint*> views = plan.Viewpoints();
  const int64_t total = static_cast<int64_t>(views.size());
  const int begin = static_cast<int>(total * options.shard_index / options.shard_count);
  const int end = static_cast<int>(total * (options.shard_index + 1) / options.shard_count);
  ObservationLog log;
  log.oblique_views.assign(model.frames.size(), 0);
  VisibilityEvaluator evaluator(caster, model, plan.camera, options.visibility);
  ProgressReporter progress("views evaluated", end - begin, options.show_progress && StderrIsTerminal());
  std::vector<CameraPose> poses;
  poses.reserve(end - begin);
  for (int v = begin; v < end; ++v) poses.push_back(views[v]->Pose());
  evaluator.EvaluateViews(poses, static_cast<uint32_t>(begin), &log, [&](int done) { progress.Advance(done); });
  progress.Finish();
  return log;
}

Evaluation EvaluateObservations(const Plan& plan, const Mesh& mesh, const SurfaceModel& model,
                                const ObservationLog& log, const std::vector<PhotographicObjectSpec>& objects,
                                const EvaluateOptions& options) {
  Evaluation evaluation;
  evaluation.options = options;
  const double stand_off = plan.StandOffM();
  CoverageCriteria& criteria = evaluation.criteria;
  criteria.target_gsd_m = plan.requirements.gsd_m;
  criteria.gsd_tolerance = options.spec.gsd_tolerance;
  criteria.min_views = options.spec.min_views;
  criteria.min_parallax_deg = options.spec.min_parallax_deg;
  criteria.reconstructability_dmax_m = options.dmax_factor * stand_off;
  NOOK_CHECK(std::abs(options.visibility.gsd_limit_m - criteria.GsdLimitM()) <= 1e-12 * criteria.GsdLimitM())
      << "observations traced at a GSD limit of " << options.visibility.gsd_limit_m << " m, criteria "
      << criteria.GsdLimitM() << " m: ResolveOptions first";
  NOOK_CHECK(!model.exposed.empty() || model.total_samples == 0) << "surface model without exposure (ExposedElements)";
  evaluation.areas_m2.resize(model.frames.size());
  for (const TriangleFrame& f : model.frames) evaluation.areas_m2[f.triangle] = f.area_m2;
  evaluation.target = SelectTargetSurface(mesh, objects, plan, options.selection, options.target_rules, &model);
  // Counted elements: on target triangles those of the target's element rule; elsewhere all (the
  // metrics of context triangles describe the whole triangle).
  std::vector<uint8_t> counted(model.total_samples, 1);
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (!evaluation.target.mask[t]) continue;
    for (uint32_t e = model.element_begin[t]; e < model.element_begin[t + 1]; ++e) counted[e] = evaluation.target.element_mask[e];
  }
  evaluation.triangles =
      ComputeTriangleMetrics(model, log, ViewCenters(plan), criteria, &evaluation.element_reasons, &counted);
  ExcludeUnexposed(model, evaluation.areas_m2, &evaluation.target);
  evaluation.mission = ComputeMissionMetrics(mesh, evaluation.areas_m2, evaluation.triangles, evaluation.target,
                                             criteria.target_gsd_m);
  evaluation.views = log.views;
  evaluation.rays = log.rays;
  evaluation.observations = static_cast<int64_t>(log.observations.size());
  evaluation.samples = model.total_samples;
  if (evaluation.mission.target.target_area_m2 <= 0) {
    evaluation.warnings.push_back("the target surface is empty: check the objects or the target selection");
  }
  if (plan.NumViewpoints() == 0) evaluation.warnings.push_back("the plan has no viewpoints");
  for (const ObjectTarget& object : evaluation.target.objects) {
    if (object.triangles.empty()) evaluation.warnings.push_back("object " + object.name + ": no target triangles (" + object.rule + ")");
  }
  return evaluation;
}

Evaluation EvaluatePlan(const Plan& plan, const Mesh& mesh, const std::vector<PhotographicObjectSpec>& objects,
                        const EvaluateOptions& input) {
  input.Validate();
  NOOK_CHECK(input.shard_count == 1) << "EvaluatePlan evaluates every view; use ObserveViews for shards";
  const EvaluateOptions options = ResolveOptions(plan, input);
  SurfaceModel model = BuildSurfaceModel(mesh, options.spec.samples_per_m2);
  const RayCaster caster(mesh);
  model.exposed = ExposedElements(model, caster, ExposureOf(options));
  const ObservationLog log = ObserveViews(plan, caster, model, options);
  return EvaluateObservations(plan, mesh, model, log, objects, options);
}

namespace {

ordered_json CriteriaJson(const Evaluation& e) {
  const CoverageCriteria& c = e.criteria;
  const EvaluateOptions& o = e.options;
  return {{"target_gsd_m", c.target_gsd_m},
          {"gsd_tolerance", c.gsd_tolerance},
          {"gsd_limit_m", (1 + c.gsd_tolerance) * c.target_gsd_m},
          {"min_views", c.min_views},
          {"min_parallax_deg", c.min_parallax_deg},
          {"max_incidence_deg", o.visibility.max_incidence_deg},
          {"samples_per_m2", o.spec.samples_per_m2},
          {"element_size_m", 1.0 / std::sqrt(o.spec.samples_per_m2)},
          {"min_range_m", o.visibility.min_range_m},
          {"max_range_m", o.visibility.max_range_m},
          {"surface_offset_m", o.visibility.surface_offset_m},
          {"reconstructability_dmax_m", c.reconstructability_dmax_m},
          {"gsd_definition", "sqrt(A_world / A_image_px) over the seen samples, local projection Jacobian with distortion"},
          {"element_definition", "each triangle is split into k x k equal sub-triangles (elements), k = ceil(sqrt(area x "
                                 "samples_per_m2)) in [1, 64]; coverage is decided per element at its centre"},
          {"covered_definition", "an element is covered when >= min_views views see it at <= gsd_limit_m, two of them "
                                 ">= min_parallax_deg apart; coverage = covered element area / target element area"}};
}

uint64_t Fnv1a(const std::string& text) {
  uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

// What the observations depend on: the views, the camera, the mesh and the visibility options.
std::string ShardFingerprint(const Plan& plan, const Mesh& mesh, const EvaluateOptions& o) {
  ordered_json views = ordered_json::array();
  for (const Viewpoint* v : plan.Viewpoints()) {
    views.push_back({v->position_m.x(), v->position_m.y(), v->position_m.z(), v->heading_deg, v->pitch_deg});
  }
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) area += mesh.TriangleArea(t);
  const ordered_json key = {{"views", views}, {"camera", PlanToJson(plan)["camera"]}, {"triangles", mesh.NumTriangles()},
                            {"area", area}, {"incidence", o.visibility.max_incidence_deg},
                            {"gsd_limit", o.visibility.gsd_limit_m}, {"samples", o.spec.samples_per_m2},
                            {"range", o.visibility.max_range_m}};
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(Fnv1a(key.dump())));
  return hex;
}

constexpr char kShardMagic[8] = {'N', 'O', 'O', 'K', 'O', 'B', 'S', '2'};

}  // namespace

ordered_json CoverageJson(const Plan& plan, const Mesh& mesh, const Evaluation& e) {
  ordered_json out;
  out["schema"] = "nook.coverage";
  out["version"] = 1;
  out["plan"] = PlanSummaryJson(plan);
  out["criteria"] = CriteriaJson(e);
  out["target"] = e.target.rule_json;
  const CoverageSummary& s = e.mission.target;
  out["coverage"] = {{"fraction", s.Fraction()},         {"target_area_m2", s.target_area_m2},
                     {"covered_area_m2", s.covered_area_m2}, {"seen_area_m2", s.seen_area_m2},
                     {"target_triangles", s.triangles},   {"covered_triangles", s.covered_triangles}};
  out["gsd_m"] = s.gsd_m.ToJson();
  out["gsd_m"]["basis"] = "best GSD per triangle, area-weighted over the seen target";
  out["median_gsd_m"] = s.median_gsd_m.ToJson();
  out["views"] = s.views.ToJson();
  ordered_json histogram = ordered_json::array();
  for (size_t v = 0; v < e.mission.view_histogram_area_m2.size(); ++v) {
    histogram.push_back({{"views", v}, {"open", v + 1 == e.mission.view_histogram_area_m2.size()},
                         {"area_m2", e.mission.view_histogram_area_m2[v]}});
  }
  out["views"]["histogram"] = histogram;
  ordered_json gsd_histogram = ordered_json::array();
  for (size_t b = 0; b < e.mission.gsd_histogram_area_m2.size(); ++b) {
    gsd_histogram.push_back({{"from_m", b * e.mission.gsd_histogram_bin_m},
                             {"to_m", b + 1 == e.mission.gsd_histogram_area_m2.size() ? -1.0 : (b + 1) * e.mission.gsd_histogram_bin_m},
                             {"area_m2", e.mission.gsd_histogram_area_m2[b]}});
  }
  out["gsd_m"]["histogram"] = gsd_histogram;
  out["min_incidence_deg"] = e.mission.min_incidence_deg.ToJson();
  out["reconstructability"] = e.mission.reconstructability.ToJson();
  ordered_json uncovered = s.ToJson()["uncovered_area_by_reason_m2"];
  out["uncovered"] = {{"area_m2", s.target_area_m2 - s.covered_area_m2}, {"by_reason_m2", uncovered}};
  ordered_json groups = ordered_json::array();
  for (const auto& [group, summary] : e.mission.groups) {
    ordered_json g = summary.ToJson();
    g["group"] = group;
    groups.push_back(g);
  }
  out["groups"] = groups;
  ordered_json objects = ordered_json::array();
  for (size_t i = 0; i < e.target.objects.size(); ++i) {
    const ObjectTarget& object = e.target.objects[i];
    ordered_json o = {{"object", object.object}, {"name", object.name}, {"type", object.type}, {"rule", object.rule}};
    o.update(e.mission.objects[i].ToJson());
    ordered_json faces = ordered_json::array();
    for (const auto& [face, summary] : e.mission.object_faces[i]) {
      ordered_json f = {{"face", face == -2 ? ordered_json("top") : ordered_json(face)}};
      f.update(summary.ToJson());
      faces.push_back(f);
    }
    if (!faces.empty()) o["faces"] = faces;
    objects.push_back(o);
  }
  out["objects"] = objects;
  double mesh_area = 0;
  for (double a : e.areas_m2) mesh_area += a;
  out["mesh"] = {{"file", plan.proxy.path.string()}, {"triangles", mesh.NumTriangles()}, {"area_m2", mesh_area},
                 {"samples", e.samples}};
  out["evaluation"] = {{"views", e.views}, {"rays", e.rays}, {"observations", e.observations}};
  out["warnings"] = e.warnings;
  return out;
}

void WriteEvaluation(const Plan& plan, const Mesh& mesh, const Evaluation& evaluation, const fs::path& dir) {
  CreateDirectories(dir);
  const ordered_json coverage = CoverageJson(plan, mesh, evaluation);
  WriteFileAtomically(dir / "coverage.json", coverage.dump(1) + "\n");
  WriteFileAtomically(dir / "triangles.csv", TrianglesCsv(mesh, evaluation));
  WriteFileAtomically(dir / "coverage.ply", CoveragePly(mesh, evaluation));
  WriteFileAtomically(dir / "report.html", ReportHtml(plan, mesh, evaluation, coverage));
}

void WriteShard(const Plan& plan, const Mesh& mesh, const EvaluateOptions& options, const ObservationLog& log,
                const fs::path& dir) {
  CreateDirectories(dir);
  const int64_t total = plan.NumViewpoints();
  std::string binary(kShardMagic, sizeof kShardMagic);
  auto append = [&](const void* data, size_t bytes) { binary.append(static_cast<const char*>(data), bytes); };
  const uint64_t count = log.observations.size(), triangles = log.oblique_views.size(), words = log.sample_masks.size();
  append(&count, sizeof count);
  append(&triangles, sizeof triangles);
  append(&words, sizeof words);
  append(log.observations.data(), count * sizeof(Observation));
  append(log.sample_masks.data(), words * sizeof(uint64_t));
  append(log.oblique_views.data(), triangles * sizeof(uint16_t));
  WriteFileAtomically(dir / "observations.bin", binary);
  const ordered_json shard = {{"schema", "nook.evaluation.shard"},
                              {"version", 1},
                              {"fingerprint", ShardFingerprint(plan, mesh, options)},
                              {"shard", options.shard_index},
                              {"shards", options.shard_count},
                              {"view_begin", total * options.shard_index / options.shard_count},
                              {"view_end", total * (options.shard_index + 1) / options.shard_count},
                              {"views", log.views},
                              {"rays", log.rays},
                              {"observations", count}};
  WriteFileAtomically(dir / "shard.json", shard.dump(1) + "\n");
}

ObservationLog ReadShards(const Plan& plan, const Mesh& mesh, const EvaluateOptions& options,
                          const std::vector<fs::path>& dirs) {
  ObservationLog merged;
  merged.oblique_views.assign(mesh.NumTriangles(), 0);
  std::vector<std::pair<int64_t, int64_t>> ranges;
  const std::string fingerprint = ShardFingerprint(plan, mesh, options);
  std::vector<std::pair<int64_t, fs::path>> order;
  for (const fs::path& dir : dirs) {
    const fs::path meta_file = dir / "shard.json";
    nlohmann::json meta;
    try {
      meta = nlohmann::json::parse(ReadFile(meta_file));
    } catch (const nlohmann::json::exception& error) {
      throw InputError(meta_file.string() + ": invalid JSON: " + error.what());
    }
    if (meta.value("schema", "") != "nook.evaluation.shard") throw InputError(meta_file.string() + ": not a shard (schema)");
    const std::string print = meta.value("fingerprint", "");
    if (print != fingerprint) {
      throw InputError(meta_file.string() + ": fingerprint " + print + " differs from this plan's " + fingerprint +
                       " (another plan, mesh or evaluation options)");
    }
    const int64_t begin = meta.value("view_begin", int64_t{-1}), end = meta.value("view_end", int64_t{-1});
    ranges.emplace_back(begin, end);
    order.emplace_back(begin, dir);
    merged.rays += meta.value("rays", int64_t{0});
    merged.views += meta.value("views", 0);
  }
  std::sort(ranges.begin(), ranges.end());
  std::sort(order.begin(), order.end());
  int64_t next = 0;
  for (const auto& [begin, end] : ranges) {
    if (begin != next) {
      throw InputError("shards do not cover the views exactly once: expected a shard starting at view " +
                       std::to_string(next) + ", found " + std::to_string(begin));
    }
    next = end;
  }
  if (next != plan.NumViewpoints()) {
    throw InputError("shards cover views [0, " + std::to_string(next) + ") of " + std::to_string(plan.NumViewpoints()) +
                     ": a shard is missing or belongs to another plan");
  }
  for (const auto& [begin, dir] : order) {  // view order, so the merged log equals a single run's
    const fs::path file = dir / "observations.bin";
    const std::string binary = ReadFile(file);
    uint64_t count = 0, triangles = 0, words = 0;
    const size_t header = sizeof kShardMagic + 3 * sizeof(uint64_t);
    if (binary.size() < header || std::memcmp(binary.data(), kShardMagic, sizeof kShardMagic) != 0) {
      throw InputError(file.string() + ": not a nook observation file of this version");
    }
    std::memcpy(&count, binary.data() + 8, sizeof count);
    std::memcpy(&triangles, binary.data() + 16, sizeof triangles);
    std::memcpy(&words, binary.data() + 24, sizeof words);
    const uint64_t limit = binary.size();  // every count is bounded by the bytes it needs, before any product overflows
    if (triangles != static_cast<uint64_t>(mesh.NumTriangles()) || count > limit / sizeof(Observation) ||
        words > limit / sizeof(uint64_t) ||
        binary.size() != header + count * sizeof(Observation) + words * sizeof(uint64_t) + triangles * sizeof(uint16_t)) {
      throw InputError(file.string() + ": size does not match a mesh of " + std::to_string(mesh.NumTriangles()) + " triangles");
    }
    // The shard's own observations and bit sets, checked before they join the merged log.
    std::vector<Observation> observations(count);
    std::memcpy(observations.data(), binary.data() + header, count * sizeof(Observation));
    const char* masks = binary.data() + header + count * sizeof(Observation);
    std::vector<uint64_t> shard_masks(words);
    std::memcpy(shard_masks.data(), masks, words * sizeof(uint64_t));
    for (size_t i = 0; i < observations.size(); ++i) {
      const Observation& o = observations[i];
      if (o.masks == kWholeTriangle) continue;
      const int k = o.triangle < triangles ? SamplesPerSide(mesh.TriangleArea(static_cast<int>(o.triangle)), options.spec.samples_per_m2) : 1;
      if (o.triangle >= triangles || o.masks > words || 2 * static_cast<uint64_t>(MaskWords(k)) > words - o.masks) {
        throw InputError(file.string() + ": observation " + std::to_string(i) + " out of range");
      }
    }
    if (merged.sample_masks.size() + words >= kWholeTriangle) throw InputError(file.string() + ": too many sample masks to merge");
    AppendObservations(observations, shard_masks, &merged);
    std::vector<uint16_t> oblique(triangles);
    std::memcpy(oblique.data(), masks + words * sizeof(uint64_t), triangles * sizeof(uint16_t));
    for (size_t t = 0; t < triangles; ++t) {
      merged.oblique_views[t] = static_cast<uint16_t>(std::min<int>(UINT16_MAX, merged.oblique_views[t] + oblique[t]));
    }
  }
  return merged;
}

}  // namespace nook::evaluation
